// The viewer, tested as a user meets it: a real window on Xvfb (started here on a free
// display), real input events from xdotool, screenshots from the viewer's P key and from
// the X server (ImageMagick's import). Shading, camera, resize, split view and errors are
// checked against `shadelab render`'s images (rendered headless in this process) and
// against exact geometry.
#include <shadelab/core/color.h>
#include <shadelab/core/image_io.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/scene_json.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <glm/common.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <poll.h>
#include <set>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

extern char** environ;

namespace shadelab::viewer::testing {
std::string dropFile(const std::string& display, unsigned long target, const std::string& path, double timeoutSeconds);
}

namespace shadelab::viewer {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

template <typename F>
bool waitFor(F done, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return done();
}

// Starts `args` with `env`, stdout and stderr into `log`. Open file descriptors without
// close-on-exec (a pipe's) are inherited. The child is killed when this process dies, so a
// crashed or timed-out test leaves no Xvfb or viewer behind.
pid_t spawn(const std::vector<std::string>& args, const std::vector<std::string>& env, const fs::path& log) {
  std::vector<char*> argv, envp;
  std::vector<std::string> a = args, e = env;
  for (std::string& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  for (std::string& s : e) envp.push_back(s.data());
  envp.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("spawn(): fork failed");
  if (pid == 0) {  // only async-signal-safe calls from here on
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    execvpe(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  return pid;
}

// This environment without the display variables (and the child switch).
std::vector<std::string> baseEnvironment() {
  std::vector<std::string> out;
  for (char** e = environ; *e; ++e) {
    const std::string s = *e;
    if (s.rfind("DISPLAY=", 0) == 0 || s.rfind("WAYLAND_DISPLAY=", 0) == 0 ||
        s.rfind("SHADELAB_VIEWER_TEST_CHILD=", 0) == 0)
      continue;
    out.push_back(s);
  }
  return out;
}

// Stops a child: SIGTERM, then SIGKILL after two seconds. Returns its exit status.
int stop(pid_t pid) {
  int status = 0;
  kill(pid, SIGTERM);
  if (!waitFor([&] { return waitpid(pid, &status, WNOHANG) == pid; }, 2.0)) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  return status;
}

// One Xvfb for the whole binary, on the display number it picks itself (-displayfd).
class XServer {
 public:
  static XServer& shared() {
    static XServer server;
    return server;
  }
  const std::string& display() const { return m_display; }
  ~XServer() {
    if (m_pid > 0) stop(m_pid);
  }

 private:
  XServer() {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("XServer: pipe failed");
    m_pid = spawn({"Xvfb", "-displayfd", std::to_string(fds[1]), "-screen", "0", "1280x800x24", "-nolisten", "tcp"},
                  baseEnvironment(), m_log.path() / "xvfb.log");
    close(fds[1]);
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    while (poll(&p, 1, 10000) > 0) {
      char c = 0;
      if (read(fds[0], &c, 1) != 1 || c == '\n') break;
      number += c;
    }
    close(fds[0]);
    if (number.empty()) throw std::runtime_error("XServer: Xvfb did not start (is the xvfb package installed?)");
    m_display = ":" + number;
  }
  test::TempDir m_log;
  pid_t m_pid = -1;
  std::string m_display;
};

std::string xdotool(const std::string& args) {
  const test::CommandResult r = test::runShell("DISPLAY=" + XServer::shared().display() + " xdotool " + args);
  if (r.exitCode != 0) throw std::runtime_error("xdotool " + args + " failed: " + r.output);
  return r.output;
}

// Until the lead registers `view` in app/commands.cpp, the viewer runs as this test binary
// in its child mode (view_entry_test.cpp); afterwards as the shadelab binary.
std::vector<std::string> viewerCommand() {
  static const bool binaryHasView = test::runShadelab("view --help >/dev/null").exitCode == 0;
  if (binaryHasView) return {SHADELAB_BINARY_PATH, "view"};
  return {fs::read_symlink("/proc/self/exe").string(), "view"};
}

class Viewer {
 public:
  Viewer(const std::vector<std::string>& args, const fs::path& scene) {
    std::vector<std::string> argv = viewerCommand();
    argv.insert(argv.end(), {"--hide-panel", "--screenshot-dir", shots().string()});
    argv.insert(argv.end(), args.begin(), args.end());
    if (!scene.empty()) argv.push_back(scene.string());
    std::vector<std::string> env = baseEnvironment();
    env.push_back("DISPLAY=" + XServer::shared().display());
    env.push_back("SHADELAB_VIEWER_TEST_CHILD=1");
    m_pid = spawn(argv, env, m_dir / "viewer.log");
    const test::CommandResult found = test::runShell("DISPLAY=" + XServer::shared().display() +
                                                     " timeout 20 xdotool search --sync --onlyvisible --name '^shadelab view$'");
    if (found.exitCode != 0) throw std::runtime_error("the viewer's window did not appear: " + log());
    m_window = found.output.substr(0, found.output.find('\n'));
    xdotool("windowfocus " + m_window);
  }
  ~Viewer() {
    if (m_pid > 0) stop(m_pid);
  }
  const std::string& window() const { return m_window; }
  fs::path shots() const { return m_dir / "shots"; }
  std::string log() const {
    std::ifstream in(m_dir / "viewer.log");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  bool alive() {
    int status = 0;
    return waitpid(m_pid, &status, WNOHANG) == 0;
  }
  // Presses `keys` (xdotool names) then P, and returns the viewer's screenshot.
  Image screenshot(const std::string& keys = "") {
    char name[64];
    std::snprintf(name, sizeof name, "shadelab-view-%04d.png", m_shots + 1);
    const fs::path next = shots() / name;
    xdotool("key " + keys + " p");
    if (!waitFor([&] { return fs::exists(next); }, 15.0))
      throw std::runtime_error("no screenshot " + next.string() + "; the viewer said: " + log());
    ++m_shots;
    return readImage(next);
  }
  // The window as the X server has it.
  Image xScreenshot() {
    char name[32];
    std::snprintf(name, sizeof name, "x%d.png", m_xShots++);
    const fs::path out = m_dir / name;
    const test::CommandResult r = test::runShell("DISPLAY=" + XServer::shared().display() + " import -window " +
                                                 m_window + " PNG24:" + out.string());
    if (r.exitCode != 0) throw std::runtime_error("import failed (is imagemagick installed?): " + r.output);
    return readImage(out);
  }
  const test::TempDir& dir() const { return m_dir; }

 private:
  test::TempDir m_dir;
  pid_t m_pid = -1;
  std::string m_window;
  int m_shots = 0, m_xShots = 0;
};

// A left drag from (x0, y0) to (x1, y1), window coordinates. The pointer first moves next
// to the start so that the viewer sees a motion event there whatever came before.
void drag(int x0, int y0, int x1, int y1) {
  xdotool("mousemove --sync " + std::to_string(x0 - 10) + " " + std::to_string(y0 - 10) + " mousemove --sync " +
          std::to_string(x0) + " " + std::to_string(y0) + " mousedown 1 mousemove --sync " + std::to_string(x1) + " " +
          std::to_string(y1) + " mouseup 1");
}

fs::path writeScene(const test::TempDir& dir, const scene::Scene& s, const std::string& name = "scene.json") {
  test::writeTextFile(dir / name, scene::sceneToJsonText(s));
  return dir / name;
}

// Statistics over the pixels of `rect` (x0, y0, x1, y1; top-left origin) that are not the
// black background.
struct Foreground {
  int count = 0;
  int minX = 1 << 30, minY = 1 << 30, maxX = -1, maxY = -1;
  double centroidX = 0.0, centroidY = 0.0;
  std::size_t distinctColors = 0;
};
Foreground foreground(const Image& img, int x0, int y0, int x1, int y1) {
  Foreground f;
  std::set<std::uint32_t> colors;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const glm::vec3 c = img.rgb(x, y);
      if (std::max({c.x, c.y, c.z}) < 0.5f / 255.0f) continue;
      ++f.count;
      f.minX = std::min(f.minX, x);
      f.maxX = std::max(f.maxX, x);
      f.minY = std::min(f.minY, y);
      f.maxY = std::max(f.maxY, y);
      f.centroidX += x;
      f.centroidY += y;
      const glm::uvec3 b(glm::round(c * 255.0f));
      colors.insert(b.x << 16 | b.y << 8 | b.z);
    }
  if (f.count > 0) {
    f.centroidX /= f.count;
    f.centroidY /= f.count;
  }
  f.distinctColors = colors.size();
  return f;
}
Foreground foreground(const Image& img) { return foreground(img, 0, 0, img.width(), img.height()); }

Image crop(const Image& img, int x0, int y0, int w, int h) {
  Image out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out.at(x, y) = img.at(x0 + x, y0 + y);
  return out;
}

// What `shadelab render` writes for `s` with `shading` (headless EGL, this process), encoded
// for display but not yet quantized to 8 bits.
Image renderEncoded(scene::Scene s, scene::Shading shading) {
  static render::Renderer renderer;
  s.render.shading = shading;
  Image image = renderer.render(scene::prepareScene(s)).image;
  applyOutputTransform(image, s.render.toneMap, s.render.exposure, s.render.encoding);
  return image;
}

TEST(Viewer, WithoutADisplayPointsToRender) {
  std::vector<std::string> cmd = viewerCommand();
  std::string line = "env -u DISPLAY -u WAYLAND_DISPLAY SHADELAB_VIEWER_TEST_CHILD=1";
  for (const std::string& a : cmd) line += " '" + a + "'";
  const test::CommandResult r = test::runShell(line);
  EXPECT_EQ(r.exitCode, 4) << r.output;  // ExitCode::NoOpenGL
  EXPECT_NE(r.output.find("shadelab: no display: the viewer needs a window (X11 or Wayland); to render without a "
                          "display use `shadelab render`"),
            std::string::npos)
      << r.output;
}

// 1, 2, 3 switch flat, Gouraud and Phong shading: each screenshot is what `shadelab render`
// makes of the same scene, the X server shows the same pixels, and flat shading is
// piecewise constant (one colour per triangle).
TEST(Viewer, ShadingKeysShowFlatGouraudAndPhong) {
  test::TempDir dir;
  const scene::Scene s = scene::sphereScene();  // 512x512, a coarse sphere at the origin
  Viewer v({"--width", "512", "--height", "512"}, writeScene(dir, s));
  const char* keys[] = {"1", "2", "3"};
  const scene::Shading shadings[] = {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong};
  Image shots[3];
  for (int i = 0; i < 3; ++i) {
    shots[i] = v.screenshot(keys[i]);
    ASSERT_EQ(shots[i].width(), 512);
    ASSERT_EQ(shots[i].height(), 512);
    // The same frame on the X server (swapped before the file was written): identical bytes.
    const Image x = v.xScreenshot();
    ASSERT_EQ(x.width(), 512);
    const test::ImageDiff shown = test::compareImages(x, shots[i], 0.5 / 255.0);
    EXPECT_EQ(shown.fractionWithin, 1.0) << keys[i] << ": the window differs from the screenshot";
    // `shadelab render`'s encoded output, before 8-bit quantization; GL's sRGB encoding and
    // the half-float buffer may round differently from core/color.cpp by one step.
    const Image ref = renderEncoded(s, shadings[i]);
    const test::ImageDiff d = test::compareImages(shots[i], ref, 1.5 / 255.0);
    EXPECT_GT(d.fractionWithin, 0.999) << keys[i] << "; the viewer said: " << v.log();
    EXPECT_LT(d.meanAbs, 0.5 / 255.0) << keys[i];
  }
  const Foreground flat = foreground(shots[0]), gouraud = foreground(shots[1]), phong = foreground(shots[2]);
  // Same silhouette in all three.
  EXPECT_EQ(flat.count, phong.count);
  EXPECT_EQ(gouraud.count, phong.count);
  // 12 stacks x 24 slices: 528 triangles, at most half facing the camera; smooth shading
  // gives (many) more colours than there are triangles.
  EXPECT_LE(flat.distinctColors, 264u);
  EXPECT_GT(gouraud.distinctColors, 4 * flat.distinctColors);
  EXPECT_GT(phong.distinctColors, 4 * flat.distinctColors);
  // Gouraud interpolates the vertices' colours, Phong lights every pixel: they differ, most
  // in the highlight, which Phong shading keeps round and bright.
  const test::ImageDiff gp = test::compareImages(shots[1], shots[2], 1.5 / 255.0);
  EXPECT_GT(gp.maxAbs, 0.1);
  EXPECT_LT(gp.fractionWithin, 0.99);
  std::printf("distinct colours: flat %zu, gouraud %zu, phong %zu; gouraud vs phong: max %.3f, mean %.4f, %.2f%% within 1.5/255\n",
              flat.distinctColors, gouraud.distinctColors, phong.distinctColors, gp.maxAbs, gp.meanAbs, 100.0 * gp.fractionWithin);
}

// A left drag of a quarter of the viewport's height turns the camera by 90 degrees about
// the target (OrbitControls' 2*pi per height): the default scene's sphere (x = -1.5) and
// cube (x = +1.5) then line up on the view axis, sphere in front.
TEST(Viewer, LeftDragOrbitsTheCamera) {
  test::TempDir dir;
  Viewer v({"--width", "640", "--height", "480"}, writeScene(dir, scene::defaultScene()));
  const Foreground before = foreground(v.screenshot());
  drag(320, 240, 440, 240);
  const Foreground after = foreground(v.screenshot());
  // Before: side by side, spread over most of the width.
  EXPECT_GT(before.maxX - before.minX, 0.6 * 640);
  // After: one behind the other, centred (the eye, both centres and the target share a
  // vertical plane), and far narrower.
  EXPECT_LT(after.maxX - after.minX, 0.45 * 640);
  EXPECT_NEAR(after.centroidX, 320.0, 0.04 * 640);
  EXPECT_GT(std::abs(after.centroidX - before.centroidX) + std::abs(after.count - before.count), 10.0);
}

// Resizing the window keeps the aspect ratio: the sphere stays round, and with a fixed
// vertical field of view its size follows the window's height.
TEST(Viewer, ResizeKeepsTheAspectRatio) {
  test::TempDir dir;
  Viewer v({"--width", "512", "--height", "512"}, writeScene(dir, scene::sphereScene()));
  const Foreground square = foreground(v.screenshot());
  xdotool("windowsize --sync " + v.window() + " 800 400");
  const Image wide = v.screenshot();
  ASSERT_EQ(wide.width(), 800);
  ASSERT_EQ(wide.height(), 400);
  const Foreground f = foreground(wide);
  const double w = f.maxX - f.minX + 1, h = f.maxY - f.minY + 1;
  EXPECT_NEAR(w / h, 1.0, 0.02);
  EXPECT_NEAR(h / double(square.maxY - square.minY + 1), 400.0 / 512.0, 0.02);
  EXPECT_NEAR(f.centroidX, 400.0, 2.0);
  EXPECT_NEAR(f.centroidY, 200.0, 2.0);
}

// H shows the panel (drawn through the cached UI layer, ui_layer.h): it covers the top left,
// over the scene, and every pixel right of it is the frame without the panel, to the byte.
TEST(Viewer, ThePanelCoversOnlyItsCorner) {
  test::TempDir dir;
  Viewer v({"--width", "768", "--height", "512"}, writeScene(dir, scene::sphereScene()));
  const Image without = v.screenshot();
  const Image with = v.screenshot("h");
  ASSERT_EQ(with.width(), 768);
  int panelPixels = 0, titleBar = 0, rightmostChanged = -1, elsewhere = 0;
  for (int y = 0; y < with.height(); ++y)
    for (int x = 0; x < with.width(); ++x) {
      if (with.rgb(x, y) == without.rgb(x, y)) continue;
      if (x < 360 + 8) ++panelPixels; else ++elsewhere;  // 360: the panel's width; 8: a tile
      titleBar += x < 360 && y < 15;
      rightmostChanged = std::max(rightmostChanged, x);
    }
  EXPECT_GT(panelPixels, 360 * 100) << "no panel at the top left";
  EXPECT_GT(titleBar, 360 * 15 * 9 / 10) << "the panel's title bar is not at the top";
  EXPECT_EQ(elsewhere, 0) << "rightmost changed pixel at x = " << rightmostChanged;
}

// --split 3: three labelled viewports with linked cameras, flat, Gouraud and Phong, each
// what `shadelab render` makes of the scene at the viewport's size.
TEST(Viewer, SplitViewShowsLabelledPanels) {
  test::TempDir dir;
  scene::Scene s = scene::sphereScene();
  Viewer v({"--width", "768", "--height", "256", "--split", "3"}, writeScene(dir, s));
  const Image shot = v.screenshot();
  ASSERT_EQ(shot.width(), 768);
  s.render.width = s.render.height = 256;
  const scene::Shading shadings[] = {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong};
  std::size_t colors[3];
  for (int i = 0; i < 3; ++i) {
    const Image panel = crop(shot, 256 * i, 0, 256, 256);
    // The label sits at the bottom left, white text on black; the scene has only black there.
    const Foreground label = foreground(panel, 0, 256 - 40, 120, 256);
    EXPECT_GT(label.count, 30) << "viewport " << i << " has no label";
    int white = 0;
    for (int y = 256 - 40; y < 256; ++y)
      for (int x = 0; x < 120; ++x) white += glm::all(glm::greaterThan(panel.rgb(x, y), glm::vec3(0.9f)));
    EXPECT_GT(white, 20) << "viewport " << i;
    // Away from the label and the separator lines, the panel is the headless render.
    const Image a = crop(panel, 2, 2, 252, 200), b = crop(renderEncoded(s, shadings[i]), 2, 2, 252, 200);
    const test::ImageDiff d = test::compareImages(a, b, 1.5 / 255.0);
    EXPECT_GT(d.fractionWithin, 0.999) << "viewport " << i;
    colors[i] = foreground(panel, 2, 2, 254, 200).distinctColors;
  }
  EXPECT_GT(colors[1], 4 * colors[0]);
  EXPECT_GT(colors[2], 4 * colors[0]);
  // Linked cameras: a drag in the first viewport turns all three alike.
  drag(128, 128, 192, 128);
  const Image turned = v.screenshot();
  // (Inset by 2 pixels: viewports 2 and 3 have a frame.)
  const Foreground f0 = foreground(turned, 2, 2, 254, 200), f2 = foreground(turned, 514, 2, 766, 200);
  EXPECT_EQ(f0.count, f2.count);
  EXPECT_NEAR(f0.centroidX + 512.0, f2.centroidX, 0.5);
}

// Dropping a file that does not exist: the error shows in the window (its red area), the
// scene stays, and the viewer keeps running; a model dropped next opens.
TEST(Viewer, DroppingAMissingFileShowsAnErrorAndLivesOn) {
  test::TempDir dir;
  Viewer v({"--width", "512", "--height", "512"}, writeScene(dir, scene::sphereScene()));
  const Foreground before = foreground(v.screenshot());
  const std::string missing = (dir / "missing.json").string();
  const std::string dropped =
      testing::dropFile(XServer::shared().display(), std::stoul(v.window()), missing, 10.0);
  ASSERT_EQ(dropped, "");
  ASSERT_TRUE(waitFor([&] { return v.log().find(missing + ": no such file") != std::string::npos; }, 10.0))
      << v.log();
  const Image shot = v.screenshot();
  int red = 0;  // the error area's background, ImVec4(0.55, 0.08, 0.08) as ImGui rounds it
  for (const glm::vec4& p : shot.pixels())
    red += glm::all(glm::lessThan(glm::abs(glm::vec3(p) * 255.0f - glm::vec3(140.0f, 20.0f, 20.0f)), glm::vec3(1.5f)));
  EXPECT_GT(red, 2000);
  EXPECT_TRUE(v.alive());
  const Foreground after = foreground(shot, 0, 0, 512, 380);  // above the error area
  EXPECT_EQ(after.count, foreground(v.screenshot(), 0, 0, 512, 380).count);  // and stays
  EXPECT_GT(after.count, before.count / 2);
  EXPECT_TRUE(v.alive());
  // A model dropped next opens, framed, and clears the error.
  test::writeTextFile(dir / "tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  ASSERT_EQ(testing::dropFile(XServer::shared().display(), std::stoul(v.window()), (dir / "tet.obj").string(), 10.0), "");
  ASSERT_TRUE(waitFor([&] { return v.log().find("tet.obj (4 triangles)") != std::string::npos; }, 10.0)) << v.log();
  const Image model = v.screenshot();
  int redLeft = 0;
  for (const glm::vec4& p : model.pixels())
    redLeft += glm::all(glm::lessThan(glm::abs(glm::vec3(p) * 255.0f - glm::vec3(140.0f, 20.0f, 20.0f)), glm::vec3(1.5f)));
  EXPECT_EQ(redLeft, 0);
  const Foreground tet = foreground(model);
  EXPECT_GT(tet.count, 512 * 512 / 20);  // framed: the bounding sphere fills the view
  EXPECT_NEAR(tet.centroidX, 256.0, 512 * 0.15);
}

// Saving the scene file reloads it and keeps the camera.
TEST(Viewer, ReloadsTheSceneFileAndKeepsTheCamera) {
  test::TempDir dir;
  scene::Scene s = scene::defaultScene();
  const fs::path file = writeScene(dir, s);
  Viewer v({"--width", "640", "--height", "480"}, file);
  drag(320, 240, 440, 240);
  const Image turned = v.screenshot();
  for (auto& [name, m] : s.materials) m.diffuse = m.ambient = glm::vec3(0.1f, 0.3f, 0.9f);  // blue
  writeScene(dir, s);
  ASSERT_TRUE(waitFor([&] { return v.log().find("changed, reloading") != std::string::npos; }, 10.0)) << v.log();
  const Image reloaded = v.screenshot();
  const Foreground a = foreground(turned), b = foreground(reloaded);
  EXPECT_EQ(a.count, b.count);  // the same view of the same geometry
  EXPECT_EQ(a.minX, b.minX);
  EXPECT_EQ(a.maxX, b.maxX);
  // ... in the new colour: blue now dominates red at the centre of the sphere.
  const glm::vec3 c = reloaded.rgb(320, int(b.centroidY));
  EXPECT_GT(c.z, c.x);
  const glm::vec3 old = turned.rgb(320, int(a.centroidY));
  EXPECT_GT(old.x, old.z);
}

}  // namespace
}  // namespace shadelab::viewer

namespace shadelab::viewer {
namespace {

// A scene shader that fails to compile (through the dev mode's SHADELAB_SHADER_DIR): the
// compiler's log shows in the window, and the viewer keeps running and answering keys.
TEST(Viewer, AShaderFailureIsShownNotFatal) {
  test::TempDir dir;
  const fs::path shaders = dir / "shaders";
  fs::copy(fs::path(SHADELAB_SOURCE_DIR) / "shaders", shaders, fs::copy_options::recursive);
  test::writeTextFile(shaders / "gl" / "scene.frag", "void main() { this is not glsl }\n");
  setenv("SHADELAB_SHADER_DIR", shaders.c_str(), 1);
  Viewer v({"--width", "512", "--height", "512"}, writeScene(dir, scene::sphereScene()));
  unsetenv("SHADELAB_SHADER_DIR");
  const Image first = v.screenshot();
  EXPECT_NE(v.log().find("scene.frag"), std::string::npos) << v.log();
  const Image second = v.screenshot("1 2 3");
  EXPECT_TRUE(v.alive());
  int red = 0;
  for (const glm::vec4& p : second.pixels())
    red += glm::all(glm::lessThan(glm::abs(glm::vec3(p) * 255.0f - glm::vec3(140.0f, 20.0f, 20.0f)), glm::vec3(1.5f)));
  EXPECT_GT(red, 2000);
  EXPECT_EQ(first.width(), 512);
}

// --shadow-map 2: the point light's six cube faces (light depth, grey) at the top right.
TEST(Viewer, ShowsTheShadowMapOfALight) {
  test::TempDir dir;
  scene::Scene s = scene::sphereScene();
  s.lights[1].shadows = scene::ShadowSettings{};
  s.lights[1].shadows->mapSize = 256;  // six faces rendered and read back: keep them small
  scene::Object floor;
  floor.name = "floor";
  scene::PrimitiveSpec plane;
  plane.primitive = "plane";
  plane.size = 6.0f;
  floor.mesh = plane;
  floor.transform.translate = {0.0f, -1.0f, 0.0f};
  s.objects.push_back(floor);
  Viewer v({"--width", "768", "--height", "512", "--shadow-map", "2"}, writeScene(dir, s));
  const Image shot = v.screenshot();
  // The overlay: two rows of three 128-pixel faces inside the top-right 430 x 320 pixels.
  int grey = 0;
  std::set<int> levels;
  for (int y = 0; y < 320; ++y)
    for (int x = 768 - 430; x < 768; ++x) {
      const glm::vec3 c = shot.rgb(x, y);
      if (c.x == c.y && c.y == c.z && c.x > 0.02f && c.x < 0.98f) {
        ++grey;
        levels.insert(int(c.x * 255.0f + 0.5f));
      }
    }
  EXPECT_GT(grey, 5000) << v.log();
  EXPECT_GT(levels.size(), 20u);  // depth varies over the sphere and the floor
}

}  // namespace
}  // namespace shadelab::viewer
