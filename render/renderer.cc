#include "render/renderer.h"

#include <GL/gl.h>

#include <cmath>
#include <cstdio>

#include "render/bitmap_font.h"
#include "render/primitive_mesh.h"
#include "render/render_error.h"

namespace capsim::render {
namespace {

std::uint8_t ToByte(float c) {
  const float clamped = c < 0.0f ? 0.0f : (c > 1.0f ? 1.0f : c);
  return static_cast<std::uint8_t>(std::lround(clamped * 255.0f));
}

Rgb ToRgb(const Color& c) { return {ToByte(c.r), ToByte(c.g), ToByte(c.b)}; }

// %.17g: the key distinguishes every distinct double, so equal sizes share one display list.
std::string Key(const char* kind, std::initializer_list<double> values) {
  std::string key = kind;
  char buf[32];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, ":%.17g", v);
    key += buf;
  }
  return key;
}

void MultMatrix(const Eigen::Isometry3d& X) {
  const Eigen::Matrix4d m = X.matrix();  // column-major, as OpenGL expects
  glMultMatrixd(m.data());
}

constexpr std::size_t kMaxDisplayLists = 4096;

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

bool IsRigid(const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) return false;
  // rotation part orthonormal to 1e-6 (poses are often float-derived)
  return (X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm() < 1e-6;
}

}  // namespace

void ValidateRenderOptions(const RenderOptions& o) {
  auto fail = [](const std::string& field, const std::string& expected) {
    throw RenderError("render options: " + field + ": expected " + expected);
  };
  ValidateResolution(o.width, o.height, "render options: resolution");
  if (!PositiveFinite(o.grid_spacing)) fail("grid_spacing", "a positive length in metres");
  if (o.grid_half_lines < 1 || o.grid_half_lines > 10000) fail("grid_half_lines", "1 .. 10000");
  if (!std::isfinite(o.grid_z) || !o.grid_center.allFinite()) fail("grid_z, grid_center", "finite");
  if (!o.light_direction_W.allFinite() || o.light_direction_W.norm() < 1e-12) {
    fail("light_direction_W", "a finite nonzero vector");
  }
  if (!(o.ambient >= 0.0f && o.ambient <= 1.0f)) fail("ambient", "a value in [0, 1]");
  if (!(o.diffuse >= 0.0f && o.diffuse <= 1.0f)) fail("diffuse", "a value in [0, 1]");
  if (o.text_scale < 1 || o.text_scale > 64) fail("text_scale", "1 .. 64");
  if (o.segments < 3 || o.segments > 1024) fail("segments", "3 .. 1024");
}

Renderer::Renderer(const RenderOptions& options, MeshCache* meshes)
    : options_((ValidateRenderOptions(options), options)),
      context_(options.width, options.height),
      own_meshes_(meshes == nullptr ? std::make_unique<MeshCache>() : nullptr),
      meshes_(meshes == nullptr ? own_meshes_.get() : meshes) {}

Renderer::~Renderer() {
  // the context's destruction frees its lists anyway; deleting them first only matters if Mesa
  // shares display lists between contexts, so a failure here is ignored
  try {
    context_.MakeCurrent();
    for (const auto& [key, list] : lists_) glDeleteLists(list, 1);
  } catch (const RenderError&) {
  }
}

void Renderer::ValidateFrame(const RenderFrame& frame) {
  for (std::size_t i = 0; i < frame.items.size(); ++i) {
    const DrawItem& item = frame.items[i];
    const Geometry& g = item.geometry;
    const std::string where = "render frame: items[" + std::to_string(i) + "]: ";
    if (!IsRigid(item.X_WG)) throw RenderError(where + "X_WG: expected a finite rigid transform");
    switch (g.kind) {
      case Geometry::Kind::kMesh:
        if (!g.scale.allFinite() || (g.scale.array() == 0.0).any()) {
          throw RenderError(where + "scale: expected finite nonzero factors");
        }
        meshes_->Get(g.mesh);
        break;
      case Geometry::Kind::kBox:
        if (!PositiveFinite(g.size.x()) || !PositiveFinite(g.size.y()) ||
            !PositiveFinite(g.size.z())) {
          throw RenderError(where + "size: expected positive box extents in metres");
        }
        break;
      case Geometry::Kind::kCapsule:
        if (PositiveFinite(g.radius) && PositiveFinite(g.length) && g.length < 2.0 * g.radius) {
          throw RenderError(where + "length: expected a capsule length >= 2 * radius");
        }
        [[fallthrough]];
      case Geometry::Kind::kSphere:
      case Geometry::Kind::kCylinder:
        if (!PositiveFinite(g.radius)) throw RenderError(where + "radius: expected > 0 m");
        if (g.kind != Geometry::Kind::kSphere && !PositiveFinite(g.length)) {
          throw RenderError(where + "length: expected > 0 m");
        }
        break;
    }
  }
  for (std::size_t i = 0; i < frame.polylines.size(); ++i) {
    for (const Eigen::Vector3d& p : frame.polylines[i].points_W) {
      if (!p.allFinite()) {
        throw RenderError("render frame: polylines[" + std::to_string(i) +
                          "]: expected finite points");
      }
    }
  }
  for (std::size_t i = 0; i < frame.arrows.size(); ++i) {
    const Arrow& a = frame.arrows[i];
    if (!a.p_WO.allFinite() || !a.direction_W.allFinite() || a.direction_W.norm() < 1e-12 ||
        !PositiveFinite(a.length) || !PositiveFinite(a.shaft_radius)) {
      throw RenderError("render frame: arrows[" + std::to_string(i) +
                        "]: expected a finite tail, a nonzero direction and positive sizes");
    }
  }
}

unsigned Renderer::PrimitiveList(const std::string& key, const TriangleMesh& mesh) {
  // sizes that change every frame (a scene animating a box's size) would otherwise grow the cache
  // without bound; a run's fixed set of shapes is far below this
  if (lists_.size() >= kMaxDisplayLists) {
    for (const auto& [old_key, old_list] : lists_) glDeleteLists(old_list, 1);
    lists_.clear();
  }
  const unsigned list = glGenLists(1);
  if (list == 0) throw RenderError("OpenGL: cannot allocate a display list for " + key);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
  glNormalPointer(GL_FLOAT, 0, mesh.normals.data());
  glNewList(list, GL_COMPILE);
  glDrawArrays(GL_TRIANGLES, 0, mesh.vertex_count());
  glEndList();
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  lists_.emplace(key, list);
  return list;
}

unsigned Renderer::MeshList(const DrawItem& item) {
  const Geometry& g = item.geometry;
  const int n = options_.segments;
  const int rings = std::max(2, n / 4);
  std::string key;
  switch (g.kind) {
    case Geometry::Kind::kMesh:
      key = "mesh:" + g.mesh;
      break;
    case Geometry::Kind::kBox:
      key = Key("box", {g.size.x(), g.size.y(), g.size.z()});
      break;
    case Geometry::Kind::kSphere:
      key = Key("sphere", {g.radius});
      break;
    case Geometry::Kind::kCylinder:
      key = Key("cylinder", {g.radius, g.length});
      break;
    case Geometry::Kind::kCapsule:
      key = Key("capsule", {g.radius, g.length});
      break;
  }
  const auto it = lists_.find(key);
  if (it != lists_.end()) return it->second;
  switch (g.kind) {
    case Geometry::Kind::kMesh:
      return PrimitiveList(key, meshes_->Get(g.mesh));
    case Geometry::Kind::kBox:
      return PrimitiveList(key, MakeBoxMesh(g.size));
    case Geometry::Kind::kSphere:
      return PrimitiveList(key, MakeSphereMesh(g.radius, n, rings));
    case Geometry::Kind::kCylinder:
      return PrimitiveList(key, MakeCylinderMesh(g.radius, g.length, n));
    case Geometry::Kind::kCapsule:
      return PrimitiveList(key, MakeCapsuleMesh(g.radius, g.length, n, rings));
  }
  return 0;
}

void Renderer::DrawGrid() {
  const RenderOptions& o = options_;
  const double half = o.grid_spacing * o.grid_half_lines;
  glDisable(GL_LIGHTING);
  glColor3f(o.grid_color.r, o.grid_color.g, o.grid_color.b);
  glLineWidth(1.0f);
  glBegin(GL_LINES);
  for (int k = -o.grid_half_lines; k <= o.grid_half_lines; ++k) {
    const double s = k * o.grid_spacing;
    glVertex3d(o.grid_center.x() + s, o.grid_center.y() - half, o.grid_z);
    glVertex3d(o.grid_center.x() + s, o.grid_center.y() + half, o.grid_z);
    glVertex3d(o.grid_center.x() - half, o.grid_center.y() + s, o.grid_z);
    glVertex3d(o.grid_center.x() + half, o.grid_center.y() + s, o.grid_z);
  }
  glEnd();
  glEnable(GL_LIGHTING);
}

void Renderer::DrawArrow(const Arrow& a) {
  // head: a cone 2.5 shaft radii wide and at most a quarter of the length
  const double head_length = std::min(0.25 * a.length, 6.0 * a.shaft_radius);
  const double shaft_length = a.length - head_length;
  Eigen::Isometry3d X_WA = Eigen::Isometry3d::Identity();
  X_WA.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), a.direction_W.normalized())
          .toRotationMatrix();
  X_WA.translation() = a.p_WO;
  glColor3f(a.color.r, a.color.g, a.color.b);
  glPushMatrix();
  MultMatrix(X_WA);
  glPushMatrix();
  glTranslated(0.0, 0.0, 0.5 * shaft_length);
  DrawItem shaft;
  shaft.geometry.kind = Geometry::Kind::kCylinder;
  shaft.geometry.radius = a.shaft_radius;
  shaft.geometry.length = shaft_length;
  glCallList(MeshList(shaft));
  glPopMatrix();
  glTranslated(0.0, 0.0, shaft_length);
  const std::string key = Key("cone", {2.5 * a.shaft_radius, head_length});
  const auto it = lists_.find(key);
  glCallList(it != lists_.end() ? it->second
                                : PrimitiveList(key, MakeConeMesh(2.5 * a.shaft_radius, head_length,
                                                                  options_.segments)));
  glPopMatrix();
}

Image Renderer::Render(const RenderFrame& frame, const Camera& camera) {
  ValidateCamera(camera, "camera");
  ValidateFrame(frame);
  const int w = options_.width;
  const int h = options_.height;
  context_.MakeCurrent();

  glViewport(0, 0, w, h);
  glClearColor(options_.background.r, options_.background.g, options_.background.b, 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);  // mesh files do not always wind consistently
  glShadeModel(GL_SMOOTH);
  glEnable(GL_NORMALIZE);  // mesh scale and any float drift in poses would denormalize normals

  glMatrixMode(GL_PROJECTION);
  const Eigen::Matrix4d projection = CalcGlProjectionMatrix(camera, w, h);
  glLoadMatrixd(projection.data());
  glMatrixMode(GL_MODELVIEW);
  const Eigen::Matrix4d view = CalcGlViewMatrix(camera);
  glLoadMatrixd(view.data());

  // a directional light: w = 0 and the position points toward the light, given in world because
  // the view matrix is loaded
  const Eigen::Vector3d to_light = -options_.light_direction_W.normalized();
  const GLfloat light_position[4] = {static_cast<GLfloat>(to_light.x()),
                                     static_cast<GLfloat>(to_light.y()),
                                     static_cast<GLfloat>(to_light.z()), 0.0f};
  const GLfloat ambient[4] = {options_.ambient, options_.ambient, options_.ambient, 1.0f};
  const GLfloat diffuse[4] = {options_.diffuse, options_.diffuse, options_.diffuse, 1.0f};
  const GLfloat none[4] = {0.0f, 0.0f, 0.0f, 1.0f};
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, none);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  glLightfv(GL_LIGHT0, GL_POSITION, light_position);
  glLightfv(GL_LIGHT0, GL_AMBIENT, ambient);
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
  glLightfv(GL_LIGHT0, GL_SPECULAR, none);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, none);

  // surfaces are pushed back a little so the grid and overlay lines lying on them stay visible
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);
  for (const DrawItem& item : frame.items) {
    glColor3f(item.color.r, item.color.g, item.color.b);
    glPushMatrix();
    MultMatrix(item.X_WG);
    if (item.geometry.kind == Geometry::Kind::kMesh) {
      glScaled(item.geometry.scale.x(), item.geometry.scale.y(), item.geometry.scale.z());
    }
    if (item.cull_back_faces) {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
    }
    glCallList(MeshList(item));
    glDisable(GL_CULL_FACE);
    glPopMatrix();
  }
  for (const Arrow& arrow : frame.arrows) DrawArrow(arrow);
  glDisable(GL_POLYGON_OFFSET_FILL);

  if (options_.grid) DrawGrid();
  glDisable(GL_LIGHTING);
  for (const Polyline& line : frame.polylines) {
    glColor3f(line.color.r, line.color.g, line.color.b);
    glLineWidth(line.width);
    glBegin(GL_LINE_STRIP);
    for (const Eigen::Vector3d& p : line.points_W) glVertex3d(p.x(), p.y(), p.z());
    glEnd();
  }
  glFinish();

  // OSMesa's buffer is RGBA, bottom row first; Image is RGB, top row first
  Image image(w, h);
  const std::uint8_t* src = context_.rgba();
  std::uint8_t* dst = image.mutable_bytes().data();
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = src + 4 * static_cast<std::size_t>(h - 1 - y) * w;
    std::uint8_t* out = dst + 3 * static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      out[3 * x] = row[4 * x];
      out[3 * x + 1] = row[4 * x + 1];
      out[3 * x + 2] = row[4 * x + 2];
    }
  }
  if (!frame.text.empty()) {
    const int s = options_.text_scale;
    DrawText(&image, 4 * s, 4 * s, frame.text, ToRgb(options_.text_color), s);
  }
  return image;
}

}  // namespace capsim::render
