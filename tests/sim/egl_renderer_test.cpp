// The EGL backend. Its own executable (ctest runs each test in a process of its own anyway): once
// libEGL is loaded a process cannot make OSMesa renderers, so the OSMesa reference images come
// from this binary re-run as a child (`--osmesa-child FILE`), which renders them before any EGL.
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "egl_renderer.h"
#include "osmesa_renderer.h"
#include "ratsim/sim/range_sensors.h"
#include "ratsim/sim/renderer.h"
#include "render_scenes.h"

extern char** environ;

namespace ratsim::sim {
namespace {

using test::ExpectDepthMatchesRays;
using test::kScene;  // the lit room shared with the other backend's tests
using test::SameBytes;

CameraView FreeView() {
  CameraView view;
  view.pos_m = {0.2, 1.5, 1.2};
  view.forward = {1, -0.6, -0.35};
  view.up = {0, 0, 1};
  view.fovy_deg = 75;
  return view;
}

// The frames both backends render for the comparison: front without and with shadows, top, and
// a free camera.
std::vector<Frame> ReferenceFrames(Renderer& renderer, const World& world) {
  RenderOptions shadows;
  shadows.shadows = true;
  return {renderer.Render(world, "front", 240, 200), renderer.Render(world, "front", 240, 200, shadows),
          renderer.Render(world, "top", 160, 120), renderer.Render(world, FreeView(), 200, 160)};
}

std::string Bytes(const std::vector<Frame>& frames) {
  std::string out;
  for (const Frame& f : frames) {
    for (const cv::Mat* m : {&f.bgr, &f.depth_m}) {
      const cv::Mat c = m->clone();  // continuous
      out.append(reinterpret_cast<const char*>(c.data), c.total() * c.elemSize());
    }
  }
  return out;
}

// Child mode: OSMesa reference frames into `file`, then the message of the refused EGL renderer
// (or "not refused") into `file`.egl.
int OsmesaChild(const std::string& file) {
  try {
    const World world = World::FromString(kScene, "scene.xml");
    OsmesaRenderer renderer;
    const std::vector<Frame> frames = ReferenceFrames(renderer, world);
    std::ofstream(file, std::ios::binary) << Bytes(frames);
    std::string refusal = "not refused";
    try {
      EglRenderer egl;
    } catch (const SimError& e) {
      refusal = e.what();
    }
    std::ofstream(file + ".egl") << refusal;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "osmesa child: " << e.what() << "\n";
    return 1;
  }
}

std::string ReadFile(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Runs this binary as the OSMesa child; false (with a reason) if it did not finish.
bool RunOsmesaChild(const std::string& file, std::string* why) {
  char exe[] = "/proc/self/exe";
  char flag[] = "--osmesa-child";
  std::vector<char> path(file.begin(), file.end());
  path.push_back('\0');
  char* argv[] = {exe, flag, path.data(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, exe, nullptr, nullptr, argv, environ) != 0) {
    *why = "posix_spawn failed";
    return false;
  }
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    *why = "child exited with status " + std::to_string(status);
    return false;
  }
  return true;
}

// An EGL renderer, or null with the reason when this machine has no usable EGL (no libEGL, no
// surfaceless platform): the tests skip then. Any other EGL failure is a test failure.
std::unique_ptr<EglRenderer> MakeEgl(std::string* skip_reason) {
  try {
    return std::make_unique<EglRenderer>();
  } catch (const SimError& e) {
    const std::string what = e.what();
    if (what.find("cannot load") != std::string::npos ||
        what.find("surfaceless") != std::string::npos) {
      *skip_reason = what;
      return nullptr;
    }
    throw;
  }
}

#define MAKE_EGL_OR_SKIP(var)                     \
  std::string var##_skip;                         \
  auto var = MakeEgl(&var##_skip);                \
  if (!var) GTEST_SKIP() << var##_skip

TEST(EglRenderer, RendersColourAndDepthThatMatchRays) {
  MAKE_EGL_OR_SKIP(renderer);
  EXPECT_EQ(renderer->backend(), "egl");
  const World world = World::FromString(kScene, "scene.xml");
  const int cam = world.CameraId("front");
  const Frame f = renderer->Render(world, cam, 240, 200);
  ASSERT_EQ(f.bgr.type(), CV_8UC3);
  ASSERT_EQ(f.bgr.size(), cv::Size(240, 200));
  ASSERT_EQ(f.depth_m.type(), CV_32FC1);
  // Sky on top, the floor close by at the bottom, a lit image.
  EXPECT_TRUE(std::isinf(f.depth_m.at<float>(0, 120)));
  EXPECT_LT(f.depth_m.at<float>(199, 120), 3.0f);
  EXPECT_GT(cv::mean(f.bgr)[0], 20);
  ExpectDepthMatchesRays(world, FixedCameraView(world, cam), f);
  const Frame free = renderer->Render(world, FreeView(), 200, 160);
  ExpectDepthMatchesRays(world, FreeView(), free);
}

TEST(EglRenderer, SameBytesAsOsmesaForTheSameScene) {
  MAKE_EGL_OR_SKIP(renderer);
  const World world = World::FromString(kScene, "scene.xml");
  const std::vector<Frame> egl = ReferenceFrames(*renderer, world);
  const std::string file = ::testing::TempDir() + "egl_test_osmesa_" + std::to_string(getpid());
  std::string why;
  ASSERT_TRUE(RunOsmesaChild(file, &why)) << why;
  const std::string osmesa = ReadFile(file);
  std::remove(file.c_str());
  std::remove((file + ".egl").c_str());
  const std::string mine = Bytes(egl);
  ASSERT_EQ(osmesa.size(), mine.size());
  // Per frame: colour levels and depth that differ (reported so a change of Mesa shows its size).
  size_t offset = 0;
  for (size_t i = 0; i < egl.size(); ++i) {
    const size_t nb = egl[i].bgr.total() * 3, nd = egl[i].depth_m.total() * 4;
    const cv::Mat ob(egl[i].bgr.size(), CV_8UC3, const_cast<char*>(osmesa.data() + offset));
    const cv::Mat od(egl[i].depth_m.size(), CV_32FC1, const_cast<char*>(osmesa.data() + offset + nb));
    offset += nb + nd;
    cv::Mat diff;
    cv::absdiff(ob, egl[i].bgr, diff);
    double max_level = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &max_level);
    EXPECT_TRUE(SameBytes(ob, egl[i].bgr))
        << "frame " << i << ": " << cv::countNonZero(diff.reshape(1)) << " channel values differ, "
        << "at most by " << max_level;
    EXPECT_TRUE(SameBytes(od, egl[i].depth_m)) << "frame " << i << " depth differs";
  }
}

TEST(EglRenderer, SecondRendererAndOtherThreadGiveTheSameBytes) {
  MAKE_EGL_OR_SKIP(a);
  const World world = World::FromString(kScene, "scene.xml");
  RenderOptions shadows;
  shadows.shadows = true;
  const Frame first = a->Render(world, "front", 240, 200, shadows);
  EglRenderer b;
  EXPECT_TRUE(SameBytes(first.bgr, b.Render(world, "front", 240, 200, shadows).bgr));
  // Interleaved in one thread, then a renderer of another thread (its own current context).
  const Frame back = a->Render(world, "front", 240, 200, shadows);
  EXPECT_TRUE(SameBytes(first.bgr, back.bgr));
  EXPECT_TRUE(SameBytes(first.depth_m, back.depth_m));
  Frame threaded;
  std::thread t([&] {
    EglRenderer c;
    threaded = c.Render(world, "front", 240, 200, shadows);
  });
  t.join();
  EXPECT_TRUE(SameBytes(first.bgr, threaded.bgr));
  EXPECT_TRUE(SameBytes(first.depth_m, threaded.depth_m));
}

TEST(EglRenderer, HeightFieldUploadAndModelChange) {
  MAKE_EGL_OR_SKIP(renderer);
  World world = World::FromString(test::kTerrainScene, "terrain.xml");
  EXPECT_NEAR(renderer->Render(world, "down", 32, 32).depth_m.at<float>(16, 16), 3.0f, 2e-3f);
  mjModel* m = world.model();
  for (int i = 0; i < m->hfield_nrow[0] * m->hfield_ncol[0]; ++i) m->hfield_data[i] = 0.5f;
  renderer->UploadHeightField(world, 0);
  EXPECT_NEAR(renderer->Render(world, "down", 32, 32).depth_m.at<float>(16, 16), 2.5f, 2e-3f);
  // Another model in the same renderer, then ForgetModel and back.
  const World room = World::FromString(kScene, "scene.xml");
  EXPECT_NEAR(renderer->Render(room, "top", 240, 200).depth_m.at<float>(100, 120), 5.0f, 0.01f);
  renderer->ForgetModel();
  EXPECT_NEAR(renderer->Render(world, "down", 32, 32).depth_m.at<float>(16, 16), 2.5f, 2e-3f);
}

TEST(RenderBackendLatch, OsmesaAfterEglIsAClearError) {
  MAKE_EGL_OR_SKIP(renderer);
  EXPECT_EQ(MakeRenderer(RenderBackend::kEgl)->backend(), "egl");
  try {
    OsmesaRenderer osmesa;
    FAIL() << "no SimError";
  } catch (const SimError& e) {
    EXPECT_NE(std::string(e.what()).find("the EGL backend is loaded in this process; OSMesa cannot "
                                         "be used beside it"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(MakeRenderer(RenderBackend::kOsmesa), SimError);
  // The EGL renderer still works.
  const World world = World::FromString(kScene, "scene.xml");
  EXPECT_EQ(renderer->Render(world, "front", 64, 48).bgr.size(), cv::Size(64, 48));
}

TEST(RenderBackendLatch, EglAfterOsmesaIsAClearError) {
  // In a fresh process (the child) that made an OSMesa renderer first.
  const std::string file = ::testing::TempDir() + "egl_test_latch_" + std::to_string(getpid());
  std::string why;
  ASSERT_TRUE(RunOsmesaChild(file, &why)) << why;
  const std::string refusal = ReadFile(file + ".egl");
  std::remove(file.c_str());
  std::remove((file + ".egl").c_str());
  EXPECT_NE(refusal.find("an OSMesa renderer was made in this process; the EGL backend cannot be "
                         "used beside it"),
            std::string::npos)
      << refusal;
}

TEST(RenderBackend, NamesAndEnvironmentDefault) {
  EXPECT_EQ(RenderBackendFromName("osmesa"), RenderBackend::kOsmesa);
  EXPECT_EQ(RenderBackendFromName("egl"), RenderBackend::kEgl);
  EXPECT_EQ(RenderBackendName(RenderBackend::kEgl), "egl");
  try {
    RenderBackendFromName("OSMesa");
    FAIL() << "no SimError";
  } catch (const SimError& e) {
    EXPECT_STREQ(e.what(), "render backend: unknown name \"OSMesa\" (osmesa or egl)");
  }
  EXPECT_THROW(RenderBackendFromName(""), SimError);

  const char* saved = std::getenv("RATSIM_RENDER_BACKEND");
  const std::string saved_value = saved ? saved : "";
  unsetenv("RATSIM_RENDER_BACKEND");
  EXPECT_EQ(DefaultRenderBackend(), RenderBackend::kOsmesa);
  setenv("RATSIM_RENDER_BACKEND", "egl", 1);
  EXPECT_EQ(DefaultRenderBackend(), RenderBackend::kEgl);
  setenv("RATSIM_RENDER_BACKEND", "vulkan", 1);
  try {
    DefaultRenderBackend();
    ADD_FAILURE() << "no SimError";
  } catch (const SimError& e) {
    EXPECT_STREQ(e.what(), "RATSIM_RENDER_BACKEND: unknown render backend \"vulkan\" (osmesa or egl)");
  }
  if (saved) {
    setenv("RATSIM_RENDER_BACKEND", saved_value.c_str(), 1);
  } else {
    unsetenv("RATSIM_RENDER_BACKEND");
  }
}

}  // namespace
}  // namespace ratsim::sim

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--osmesa-child") {
    return ratsim::sim::OsmesaChild(argv[2]);
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
