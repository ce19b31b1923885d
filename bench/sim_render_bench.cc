// Frames per second for a full scene frame of scenes/drag.yaml (arm URDF meshes, EPM, 30 tether
// links, capsule, floor, barriers, trace, EPM axis, text) built by sim::RenderFrameBuilder from a
// live World and drawn by render::Renderer, at 640x480 and 1280x720. items_per_second = frames/s.
// Building the frame (FK of the URDF links) is included; the physics step is not.
//   build-renderapp/bench/sim_render_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "render/renderer.h"
#include "sim_render/render_frame_builder.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "sim/world.h"

namespace capsim::sim {
namespace {

void BM_SceneFrame(benchmark::State& bench) {
  const Scene scene = LoadScene(
      (std::filesystem::path(__FILE__).parent_path().parent_path() / "scenes/drag.yaml").string(), {});
  ArmModel arm;
  arm.chain = LoadSceneChain(scene);
  World world(scene, &arm);
  for (int i = 0; i < 50; ++i) world.Step();
  RenderFrameBuilder builder(scene);
  render::RenderOptions options;
  options.width = static_cast<int>(bench.range(0));
  options.height = static_cast<int>(bench.range(1));
  render::Renderer renderer(options);
  const FrameState state = FrameStateFromWorld(world);
  for (int i = 0; i < 300; ++i) builder.Build(state);  // a trace of 300 points, as mid-run
  for (auto _ : bench) {
    const render::RenderFrame frame = builder.Build(state);
    benchmark::DoNotOptimize(renderer.Render(frame, builder.MakeCamera(state)));
  }
  bench.SetItemsProcessed(bench.iterations());
}
BENCHMARK(BM_SceneFrame)->Args({640, 480})->Args({1280, 720})->Iterations(60)->UseRealTime()->Unit(benchmark::kMillisecond);  // llvmpipe rasterizes on its own threads: wall time

}  // namespace
}  // namespace capsim::sim

BENCHMARK_MAIN();
