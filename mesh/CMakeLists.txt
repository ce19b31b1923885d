# Mesh files through assimp, as triangle soups: drawn by render/, and turned into collision shapes
# by sim/ (the arm's URDF collision meshes).
capsim_add_library(mesh ${CMAKE_CURRENT_SOURCE_DIR} capsim::common assimp::assimp Eigen3::Eigen)
