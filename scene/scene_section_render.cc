// The `render:` section: how `capsim run --video` and `capsim render` draw the scene.
//   render:
//     view: overview | follow    # overview: the arm, EPM, barriers and capsule in one frame;
//                                # follow: a close-up that tracks the capsule
//     camera: {position: [x, y, z], target: [x, y, z], fov_deg: 45}   # fixed camera (overrides view)
//     follow_distance: 0.35      # m, eye to capsule in the follow view
//     width: 640                 # pixels, even, 16..4096
//     height: 480                # pixels, even, 16..4096
//     fps: 30                    # frames per simulated second, (0, 240]
// Every key is optional; the CLI's --view/--width/--height/--fps override them.
#include "scene/scene_sections.h"

namespace capsim::sim {

using scene_yaml::MapReader;
using scene_yaml::Range;

void ParseRenderSection(const scene_yaml::SourceInfo& src, const YAML::Node& node, Scene* scene) {
  MapReader r(src, node, "render");
  RenderSpec& spec = scene->render;
  std::string view;
  if (r.Read("view", &view)) {
    if (view == "overview") {
      spec.view = RenderSpec::View::kOverview;
    } else if (view == "follow") {
      spec.view = RenderSpec::View::kFollow;
    } else {
      r.Fail("view", "expected overview or follow, got \"" + view + "\"");
    }
  }
  if (r.Has("camera")) {
    MapReader c = r.Map("camera");
    spec.has_camera = true;
    c.Read("position", &spec.camera_position, Range::Closed(-100, 100));
    c.Read("target", &spec.camera_target, Range::Closed(-100, 100));
    c.Read("fov_deg", &spec.fov_deg, Range::LeftOpen(0, 170));
    c.Finish();
    if ((spec.camera_position - spec.camera_target).norm() < 1e-6) {
      c.Fail("target", "expected a target away from the camera position");
    }
  }
  r.Read("follow_distance", &spec.follow_distance, Range::LeftOpen(0, 100));
  r.Read("width", &spec.width, 16, 4096);
  r.Read("height", &spec.height, 16, 4096);
  r.Read("fps", &spec.fps, Range::LeftOpen(0, 240));
  r.Finish();
  if (spec.width % 2 != 0) r.Fail("width", "expected an even number (H.264 yuv420p), got " + std::to_string(spec.width));
  if (spec.height % 2 != 0) r.Fail("height", "expected an even number (H.264 yuv420p), got " + std::to_string(spec.height));
}

}  // namespace capsim::sim
