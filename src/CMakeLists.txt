# Layers (DESIGN §2): core ← io ← bus ← backends; web (HTTP/WebSocket, no DDS); nodes use bus + core + io + web;
# cli uses nodes.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(bus)
add_subdirectory(backends)
add_subdirectory(web)
add_subdirectory(nodes)
add_subdirectory(cli)
