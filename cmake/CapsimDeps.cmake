# Simulator-side dependencies as imported targets. Bullet is the float64 build (BT_USE_DOUBLE_PRECISION):
# CMake's own FindBullet would pick the single-precision one (docs/physics.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
include(CapsimSceneDeps)  # urdfdom, yaml-cpp, CLI11, Threads (both configurations)
find_package(nlohmann_json 3 REQUIRED)
find_package(assimp REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
