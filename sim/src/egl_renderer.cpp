#include "egl_renderer.h"

// Types and constants only: every entry point is resolved at run time, so nothing links libEGL
// (its mere presence in a process breaks OSMesa's contexts, see renderer.h).
#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>

#include <cstdio>
#include <string>

#include "gl_scene.h"

namespace ratsim::sim {
namespace {

constexpr char kEglLibrary[] = "libEGL.so.1";

// The EGL entry points and the one surfaceless display every EglRenderer shares. The display is
// initialised once and never terminated: eglTerminate would pull it from under live contexts.
struct EglApi {
  PFNEGLGETERRORPROC GetError = nullptr;
  PFNEGLGETPROCADDRESSPROC GetProcAddress = nullptr;
  PFNEGLQUERYSTRINGPROC QueryString = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC GetPlatformDisplayEXT = nullptr;
  PFNEGLINITIALIZEPROC Initialize = nullptr;
  PFNEGLCHOOSECONFIGPROC ChooseConfig = nullptr;
  PFNEGLBINDAPIPROC BindAPI = nullptr;
  PFNEGLCREATECONTEXTPROC CreateContext = nullptr;
  PFNEGLDESTROYCONTEXTPROC DestroyContext = nullptr;
  PFNEGLMAKECURRENTPROC MakeCurrent = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC GetCurrentContext = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLConfig config = nullptr;
};

EglApi g_egl;  // written once under the backend latch's lock, read-only afterwards

std::string Hex(EGLint code) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04X", static_cast<unsigned>(code));
  return buf;
}

[[noreturn]] void Fail(const std::string& what) {
  throw SimError("render: " + what + " failed (EGL error " + Hex(g_egl.GetError()) + ")");
}

template <typename F>
F Resolve(void* lib, const char* name) {
  void* p = dlsym(lib, name);
  if (!p) throw SimError(std::string("render: ") + kEglLibrary + " has no " + name);
  return reinterpret_cast<F>(p);
}

void InitEgl(void* lib);

// RTLD_GLOBAL: MuJoCo's loader must find eglGetProcAddress in the process to load GL for these
// contexts (otherwise it would take OSMesa's, which ratsim_sim links). On failure libEGL is
// closed again, so that the process can still use OSMesa.
void LoadEgl() {
  void* lib = dlopen(kEglLibrary, RTLD_NOW | RTLD_GLOBAL);
  if (!lib) {
    const char* why = dlerror();
    throw SimError(std::string("render: cannot load ") + kEglLibrary + " for the EGL backend (" +
                   (why ? why : "unknown reason") + "; Debian packages libegl1 libegl-mesa0)");
  }
  try {
    InitEgl(lib);
  } catch (...) {
    g_egl = EglApi{};
    dlclose(lib);
    throw;
  }
}

void InitEgl(void* lib) {
  EglApi& e = g_egl;
  e.GetError = Resolve<PFNEGLGETERRORPROC>(lib, "eglGetError");
  e.GetProcAddress = Resolve<PFNEGLGETPROCADDRESSPROC>(lib, "eglGetProcAddress");
  e.QueryString = Resolve<PFNEGLQUERYSTRINGPROC>(lib, "eglQueryString");
  e.Initialize = Resolve<PFNEGLINITIALIZEPROC>(lib, "eglInitialize");
  e.ChooseConfig = Resolve<PFNEGLCHOOSECONFIGPROC>(lib, "eglChooseConfig");
  e.BindAPI = Resolve<PFNEGLBINDAPIPROC>(lib, "eglBindAPI");
  e.CreateContext = Resolve<PFNEGLCREATECONTEXTPROC>(lib, "eglCreateContext");
  e.DestroyContext = Resolve<PFNEGLDESTROYCONTEXTPROC>(lib, "eglDestroyContext");
  e.MakeCurrent = Resolve<PFNEGLMAKECURRENTPROC>(lib, "eglMakeCurrent");
  e.GetCurrentContext = Resolve<PFNEGLGETCURRENTCONTEXTPROC>(lib, "eglGetCurrentContext");

  const char* client_ext = e.QueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client_ext || std::string(client_ext).find("EGL_MESA_platform_surfaceless") == std::string::npos) {
    throw SimError("render: EGL has no surfaceless platform (EGL_MESA_platform_surfaceless; Mesa's "
                   "libegl-mesa0 provides it)");
  }
  e.GetPlatformDisplayEXT =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(e.GetProcAddress("eglGetPlatformDisplayEXT"));
  if (!e.GetPlatformDisplayEXT) throw SimError("render: EGL has no eglGetPlatformDisplayEXT");
  e.display = e.GetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (e.display == EGL_NO_DISPLAY) Fail("eglGetPlatformDisplayEXT(surfaceless)");
  EGLint major = 0, minor = 0;
  if (!e.Initialize(e.display, &major, &minor)) Fail("eglInitialize(surfaceless)");

  // The surface type is irrelevant (no surface is made) but Mesa lists no config without one.
  const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                            EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                            EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                            EGL_DEPTH_SIZE, 24,
                            EGL_NONE};
  EGLint count = 0;
  if (!e.ChooseConfig(e.display, attribs, &e.config, 1, &count)) Fail("eglChooseConfig");
  if (count < 1) {
    throw SimError("render: EGL offers no OpenGL config with 8-bit RGBA and 24-bit depth");
  }
  if (!e.BindAPI(EGL_OPENGL_API)) Fail("eglBindAPI(EGL_OPENGL_API)");
}

}  // namespace

struct EglRenderer::Impl {
  explicit Impl(const RendererConfig& config) : scene(config) {}

  // eglGetCurrentContext is per thread: another renderer of this thread may have taken over.
  void MakeCurrent() {
    if (g_egl.GetCurrentContext() == context) return;
    if (!g_egl.MakeCurrent(g_egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      Fail("eglMakeCurrent");
    }
  }

  Frame Render(const World& world, const detail::ViewRequest& view, int width, int height,
               const RenderOptions& options) {
    detail::CheckImageSize(width, height);
    int off_w = 0, off_h = 0;
    scene.RequiredSize(world.model(), width, height, &off_w, &off_h);
    MakeCurrent();
    scene.Prepare(world.model(), off_w, off_h);
    return scene.Draw(world, view, width, height, options);
  }

  EGLContext context = EGL_NO_CONTEXT;
  detail::GlScene scene;
};

EglRenderer::EglRenderer(const RendererConfig& config) : impl_(std::make_unique<Impl>(config)) {
  InstallMujocoHandlers();
  detail::ClaimRenderBackend(RenderBackend::kEgl, LoadEgl);
  // eglBindAPI is per thread: bind again for renderers made in other threads.
  if (!g_egl.BindAPI(EGL_OPENGL_API)) Fail("eglBindAPI(EGL_OPENGL_API)");
  // Compatibility profile: MuJoCo 2.2.2's renderer is fixed-function GL.
  const EGLint attribs[] = {EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL_NONE};
  impl_->context = g_egl.CreateContext(g_egl.display, g_egl.config, EGL_NO_CONTEXT, attribs);
  if (impl_->context == EGL_NO_CONTEXT) Fail("eglCreateContext(OpenGL compatibility profile)");
}

EglRenderer::~EglRenderer() {
  if (impl_->scene.prepared()) {
    try {
      impl_->MakeCurrent();
    } catch (const SimError&) {
      // Nothing more to do: the context goes away below with its objects.
    }
    impl_->scene.Release();
  }
  // A context still current is only marked for deletion: release it from this thread first.
  if (g_egl.GetCurrentContext() == impl_->context) {
    g_egl.MakeCurrent(g_egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  g_egl.DestroyContext(g_egl.display, impl_->context);
}

Frame EglRenderer::Render(const World& world, int camera_id, int width, int height,
                          const RenderOptions& options) {
  return impl_->Render(world, detail::ViewRequest::ModelCamera(world, camera_id), width, height,
                       options);
}

Frame EglRenderer::Render(const World& world, const CameraView& camera, int width, int height,
                          const RenderOptions& options) {
  return impl_->Render(world, detail::ViewRequest::Free(camera), width, height, options);
}

void EglRenderer::UploadHeightField(const World& world, int hfield_id) {
  if (impl_->scene.prepared()) impl_->MakeCurrent();
  impl_->scene.UploadHeightField(world.model(), hfield_id);
}

void EglRenderer::ForgetModel() {
  if (!impl_->scene.prepared()) return;
  impl_->MakeCurrent();
  impl_->scene.Release();
}

}  // namespace ratsim::sim
