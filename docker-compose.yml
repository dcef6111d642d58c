# The deployment of `make up`, as containers: a Zenoh router, the simulator server and the
# planner service on one cell. Swap the `simulator` service for a hardware bridge to drive a
# real arm; the planner does not change. The nodes connect to the router through the JSON5
# configs in deploy/zenoh/secure/ (ZENOH_CONFIG), so no code changes between hosts.
#
# Secure by default: the router speaks TLS only, with mutual authentication against the
# cell's CA, and holds the access-control rules (default deny; access control sees the first
# hop, and every message enters through the router): only the planner may send trajectories
# and commands, only the executor results and state, only the operator jobs, a monitor only
# subscribes (protocol/src/touchpath/protocol/secure.py). Make the certificates first, in ./certs
# (or TOUCHPATH_CERTS):
#   touchpath certs --out certs --cell cell1
# and from the host use the operator's certificate:
#   touchpath run part_extraction --secure certs --connect tls/127.0.0.1:7447
# The router's rules name the cell: for another CELL regenerate deploy/zenoh/secure/ with
# `python -m touchpath.protocol.secure deploy/zenoh/secure CELL`. (deploy/zenoh/router.json5
# and client.json5 are the plain TCP configs, for a trusted development network only.)
#
# Accepted by Compose v2 (`docker compose`) and by Debian's docker-compose 1.29, which knows
# no top-level `name:`; give the project name on the command line instead:
#   docker compose -p touchpath up -d --build     (or: docker-compose -p touchpath ...)
#   touchpath run part_extraction --secure certs --connect tls/127.0.0.1:7447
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
      - ./deploy/zenoh/secure/router.json5:/etc/zenoh/router.json5:ro
      # Each service gets the CA and its own role's key alone (router.key opens the cell).
      - ${TOUCHPATH_CERTS:-./certs}/ca.pem:/etc/touchpath/certs/ca.pem:ro
      - ${TOUCHPATH_CERTS:-./certs}/router.pem:/etc/touchpath/certs/router.pem:ro
      - ${TOUCHPATH_CERTS:-./certs}/router.key:/etc/touchpath/certs/router.key:ro
    ports:
      # The host side of the router: ROUTER_PORT (default 7447) on loopback only.
      - "127.0.0.1:${ROUTER_PORT:-7447}:7447"

  simulator:
    <<: *node
    command: ["sim", "--scene", "${SCENE:-part_extraction}", "--cell", "${CELL:-cell1}"]
    environment:
      ZENOH_CONFIG: /etc/zenoh/executor.json5
    volumes:
      - ./deploy/zenoh/secure/executor.json5:/etc/zenoh/executor.json5:ro
      - ${TOUCHPATH_CERTS:-./certs}/ca.pem:/etc/touchpath/certs/ca.pem:ro
      - ${TOUCHPATH_CERTS:-./certs}/executor.pem:/etc/touchpath/certs/executor.pem:ro
      - ${TOUCHPATH_CERTS:-./certs}/executor.key:/etc/touchpath/certs/executor.key:ro

  planner:
    <<: *node
    command: ["planner", "--cell", "${CELL:-cell1}"]
    environment:
      ZENOH_CONFIG: /etc/zenoh/planner.json5
      TOUCHPATH_STORE: /data/touchpath.sqlite3
    volumes:
      - ./deploy/zenoh/secure/planner.json5:/etc/zenoh/planner.json5:ro
      - ${TOUCHPATH_CERTS:-./certs}/ca.pem:/etc/touchpath/certs/ca.pem:ro
      - ${TOUCHPATH_CERTS:-./certs}/planner.pem:/etc/touchpath/certs/planner.pem:ro
      - ${TOUCHPATH_CERTS:-./certs}/planner.key:/etc/touchpath/certs/planner.key:ro
      - runs:/data

volumes:
  runs: {}
