#pragma once
// Draws a RenderFrame through a Camera into an RGB Image with legacy fixed-function OpenGL on
// OSMesa: one directional light (ambient + diffuse, no specular, so a surface's hue is its colour's
// hue), smooth shading, a floor grid for scale, primitives and assimp meshes, depth-tested overlay
// lines and arrows, and the frame's text line in the bitmap font. The same frame and camera give
// the same bytes (tests/render/renderer_test.cc).
#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>

#include "render/camera.h"
#include "render/image.h"
#include "render/mesh_cache.h"
#include "render/osmesa_context.h"
#include "render/render_frame.h"

namespace capsim::render {

struct RenderOptions {
  int width = 640;   // pixels
  int height = 480;  // pixels
  Color background{0.13f, 0.14f, 0.17f};
  bool grid = true;                                       // draw the floor grid
  double grid_z = 0.0;                                    // height of the grid plane, m
  Eigen::Vector2d grid_center = Eigen::Vector2d::Zero();  // (x, y) of the grid centre, m
  double grid_spacing = 0.05;                             // distance between grid lines, m, > 0
  int grid_half_lines = 20;                               // lines each side of the centre, >= 1
  Color grid_color{0.45f, 0.47f, 0.50f};
  Eigen::Vector3d light_direction_W{-0.3, 0.4, -1.0};  // direction the light travels, any length
  float ambient = 0.35f;                               // ambient light intensity, [0, 1]
  float diffuse = 0.65f;                               // diffuse light intensity, [0, 1]
  Color text_color{1.0f, 1.0f, 1.0f};
  int text_scale = 2;  // font pixel size, >= 1
  int segments = 32;   // facets around the axis of round primitives, >= 3
};

// Throws RenderError naming "render options: <field>" for values outside the ranges above.
void ValidateRenderOptions(const RenderOptions& options);

class Renderer {
 public:
  // Validates the options and creates the OSMesa context (RenderError on failure). Meshes come from
  // `meshes` if given (not owned; must outlive the renderer), else from a cache of its own.
  explicit Renderer(const RenderOptions& options, MeshCache* meshes = nullptr);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Throws RenderError naming the item ("render frame: items[3]: ...") for a non-finite pose, a
  // nonpositive size, a capsule shorter than its diameter, or a mesh that cannot be read; loads
  // the meshes, so calling it before a run makes bad meshes fail early.
  void ValidateFrame(const RenderFrame& frame);

  // ValidateFrame(), ValidateCamera(), then draws. Deterministic.
  Image Render(const RenderFrame& frame, const Camera& camera);

  const RenderOptions& options() const { return options_; }
  MeshCache& meshes() { return *meshes_; }

 private:
  unsigned MeshList(const DrawItem& item);
  unsigned PrimitiveList(const std::string& key, const TriangleMesh& mesh);
  void DrawGrid();
  void DrawArrow(const Arrow& arrow);

  RenderOptions options_;
  OsmesaContext context_;
  std::unique_ptr<MeshCache> own_meshes_;
  MeshCache* meshes_;
  // compiled display lists, keyed by mesh path or primitive parameters
  std::map<std::string, unsigned> lists_;
};

}  // namespace capsim::render
