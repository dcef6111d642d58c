# One image for every touchpath service; docker-compose.yml picks the command.
FROM python:3.11-slim-bookworm

# libegl1 + libgl1: MuJoCo's offscreen renderer (MUJOCO_GL=egl) for reports and snapshots.
RUN apt-get update \
    && apt-get install -y --no-install-recommends libegl1 libgl1 make \
    && rm -rf /var/lib/apt/lists/*
RUN pip install --no-cache-dir "uv>=0.5"

WORKDIR /app
# The workspace members the services run (each folder: pyproject.toml + src/touchpath/<pkg>/).
# Not bench/: the root project `touchpath` depends on every member but touchpath-bench, and
# syncing the root alone (no --all-packages) installs exactly those.
COPY pyproject.toml uv.lock README.md ./
COPY geometry ./geometry
COPY protocol ./protocol
COPY bridge ./bridge
COPY scenes ./scenes
COPY planner ./planner
COPY simulator ./simulator
COPY touchpath ./touchpath
RUN UV_PYTHON_DOWNLOADS=never uv sync --frozen --all-extras --no-dev

# NUMBA_CACHE_DIR: numba's machine code lives in the image, written by the warm-up below, so a
# planner container loads the compiled optimiser instead of compiling it
# (planner/src/touchpath/planner/warmup.py).
ENV PATH=/app/.venv/bin:$PATH \
    MUJOCO_GL=egl \
    NUMBA_CACHE_DIR=/app/.numba-cache \
    TOUCHPATH_STORE=/data/touchpath.sqlite3
RUN python -m touchpath.planner.warmup
VOLUME ["/data"]
ENTRYPOINT ["touchpath"]
