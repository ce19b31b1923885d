# Dependencies of scene loading (sim/scene*, sim/chain_loader: capsim_scene) and of the hardware
# program capsim-control: needed in both configurations, none of them Bullet, OSMesa or assimp.
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
