# The deployment of `make up`, as containers: a Zenoh router, the simulator server and the
# planner service on one cell. Swap the `simulator` service for a hardware bridge to drive a
# real arm; the planner does not change. The nodes connect to the router through the JSON5
# configs in deploy/zenoh/ (ZENOH_CONFIG), so no code changes between hosts.
#
# Accepted by Compose v2 (`docker compose`) and by Debian's docker-compose 1.29, which knows
# no top-level `name:`; give the project name on the command line instead:
#   docker compose -p touchpath up -d --build     (or: docker-compose -p touchpath ...)
#   touchpath run part_extraction --connect tcp/127.0.0.1:7447
#   docker compose -p touchpath down
# ROUTER_PORT=N publishes the router on host port N instead of 7447 (tests/deploy uses a free one).

x-node: &node
  build: .
  image: touchpath:latest
  restart: unless-stopped
  depends_on:
    - router
  environment:
    CELL: ${CELL:-cell1}

services:
  router:
    image: eclipse/zenoh:1.10.2
    restart: unless-stopped
    command: ["--config", "/etc/zenoh/router.json5"]
    volumes:
      - ./deploy/zenoh/router.json5:/etc/zenoh/router.json5:ro
    ports:
      # The host side of the router: ROUTER_PORT (default 7447) on loopback only.
      - "127.0.0.1:${ROUTER_PORT:-7447}:7447"

  simulator:
    <<: *node
    command: ["sim", "--scene", "${SCENE:-part_extraction}", "--cell", "${CELL:-cell1}"]
    environment:
      ZENOH_CONFIG: /etc/zenoh/client.json5
    volumes:
      - ./deploy/zenoh/client.json5:/etc/zenoh/client.json5:ro

  planner:
    <<: *node
    command: ["planner", "--cell", "${CELL:-cell1}"]
    environment:
      ZENOH_CONFIG: /etc/zenoh/client.json5
      TOUCHPATH_STORE: /data/touchpath.sqlite3
    volumes:
      - ./deploy/zenoh/client.json5:/etc/zenoh/client.json5:ro
      - runs:/data

volumes:
  runs: {}
