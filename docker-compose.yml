# The deployment of `make up`, as containers: a Zenoh router, the simulator server and the
# planner service on one cell. Swap the `simulator` service for a hardware bridge to drive a
# real arm; the planner does not change. The nodes connect to the router through the JSON5
# configs in deploy/zenoh/ (ZENOH_CONFIG), so no code changes between hosts.
name: touchpath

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
      - "127.0.0.1:7447:7447"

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
