# Dependencies of scene loading (scene/: capsim_scene) and of the hardware
# program capsim-control: needed in both configurations, none of them Bullet, OSMesa or assimp.
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
