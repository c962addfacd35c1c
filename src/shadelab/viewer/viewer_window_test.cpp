// The viewer, tested as a user meets it: a real window on Xvfb (started here on a free
// display), real input events from xdotool, screenshots from the viewer's P key and from
// the X server (ImageMagick's import). Shading, camera, resize, split view and errors are
// checked against `shadelab render`'s images (rendered headless in this process) and
// against exact geometry.
#include <shadelab/core/color.h>
#include <shadelab/core/image_io.h>
#include <shadelab/environment/equirect.h>
#include <shadelab/environment/presets.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/framing.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/viewer/layout.h>
#include <shadelab/viewer/orbit_camera.h>

#include "support/shading_reference.h"
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <thread>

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

// This environment without the display variables.
std::vector<std::string> baseEnvironment() {
  std::vector<std::string> out;
  for (char** e = environ; *e; ++e) {
    const std::string s = *e;
    if (s.rfind("DISPLAY=", 0) == 0 || s.rfind("WAYLAND_DISPLAY=", 0) == 0) continue;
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

std::vector<std::string> viewerCommand() { return {SHADELAB_BINARY_PATH, "view"}; }

class Viewer {
 public:
  Viewer(const std::vector<std::string>& args, const fs::path& scene) {
    std::vector<std::string> argv = viewerCommand();
    argv.insert(argv.end(), {"--hide-panel", "--screenshot-dir", shots().string()});
    argv.insert(argv.end(), args.begin(), args.end());
    if (!scene.empty()) argv.push_back(scene.string());
    std::vector<std::string> env = baseEnvironment();
    env.push_back("DISPLAY=" + XServer::shared().display());
    m_pid = spawn(argv, env, m_dir / "viewer.log");
    const test::CommandResult found =
        test::runShell("DISPLAY=" + XServer::shared().display() +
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

// A left drag for the panel (ImGui), in steps a frame apart: ImGui reads the button once
// per frame, so a press, the motion and a release arriving together would be one click.
void slowDrag(int x0, int y0, int x1, int y1) {
  auto at = [](int x, int y) { return " mousemove --sync " + std::to_string(x) + " " + std::to_string(y); };
  xdotool(at(x0 - 2, y0) + at(x0, y0));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  xdotool("mousedown 1");
  for (int i = 1; i <= 10; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    xdotool(at(x0 + (x1 - x0) * i / 10, y0 + (y1 - y0) * i / 10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  xdotool("mouseup 1");
}

// A click for the panel, the button held for a few frames (as slowDrag).
void slowClick(int x, int y) {
  xdotool("mousemove --sync " + std::to_string(x - 2) + " " + std::to_string(y) + " mousemove --sync " +
          std::to_string(x) + " " + std::to_string(y));
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  xdotool("mousedown 1");
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  xdotool("mouseup 1");
}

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
Image renderEncoded(scene::Scene s, scene::Shading shading, render::BackendKind backend = render::BackendKind::Gl) {
  static render::Renderer renderer;
  s.render.shading = shading;
  render::RenderOptions options;
  options.backend = backend;
  Image image = renderer.render(scene::prepareScene(s), options).image;
  applyOutputTransform(image, s.render.toneMap, s.render.exposure, s.render.encoding);
  return image;
}

TEST(Viewer, WithoutADisplayPointsToRender) {
  std::vector<std::string> cmd = viewerCommand();
  std::string line = "env -u DISPLAY -u WAYLAND_DISPLAY";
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
  std::printf(
      "distinct colours: flat %zu, gouraud %zu, phong %zu; gouraud vs phong: max %.3f, mean %.4f, %.2f%% within "
      "1.5/255\n",
      flat.distinctColors, gouraud.distinctColors, phong.distinctColors, gp.maxAbs, gp.meanAbs,
      100.0 * gp.fractionWithin);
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
  // ImGui hides a window on the frame it first appears in (to size it): H and P handled in
  // one frame, on a loaded machine, would shoot that frame. Wait until the window shows it.
  xdotool("key h");
  ASSERT_TRUE(waitFor([&] { return v.xScreenshot().rgb(100, 5) != without.rgb(100, 5); }, 10.0)) << v.log();
  const Image with = v.screenshot();
  ASSERT_EQ(with.width(), 768);
  int panelPixels = 0, titleBar = 0, rightmostChanged = -1, elsewhere = 0;
  for (int y = 0; y < with.height(); ++y)
    for (int x = 0; x < with.width(); ++x) {
      if (with.rgb(x, y) == without.rgb(x, y)) continue;
      if (x < 360 + 8) ++panelPixels;
      else ++elsewhere;  // 360: the panel's width; 8: a tile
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
  const std::string dropped = testing::dropFile(XServer::shared().display(), std::stoul(v.window()), missing, 10.0);
  ASSERT_EQ(dropped, "");
  ASSERT_TRUE(waitFor([&] { return v.log().find(missing + ": no such file") != std::string::npos; }, 10.0)) << v.log();
  const Image shot = v.screenshot();
  int red = 0;  // the error area's background, ImVec4(0.55, 0.08, 0.08) as ImGui rounds it
  for (const glm::vec4& p : shot.pixels())
    red += glm::all(glm::lessThan(glm::abs(glm::vec3(p) * 255.0f - glm::vec3(140.0f, 20.0f, 20.0f)), glm::vec3(1.5f)));
  EXPECT_GT(red, 2000);
  EXPECT_TRUE(v.alive());
  const Foreground after = foreground(shot, 0, 0, 512, 380);                 // above the error area
  EXPECT_EQ(after.count, foreground(v.screenshot(), 0, 0, 512, 380).count);  // and stays
  EXPECT_GT(after.count, before.count / 2);
  EXPECT_TRUE(v.alive());
  // A model dropped next opens, framed, and clears the error.
  test::writeTextFile(dir / "tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  ASSERT_EQ(testing::dropFile(XServer::shared().display(), std::stoul(v.window()), (dir / "tet.obj").string(), 10.0),
            "");
  ASSERT_TRUE(waitFor([&] { return v.log().find("tet.obj (4 triangles)") != std::string::npos; }, 10.0)) << v.log();
  const Image model = v.screenshot();
  int redLeft = 0;
  for (const glm::vec4& p : model.pixels())
    redLeft +=
        glm::all(glm::lessThan(glm::abs(glm::vec3(p) * 255.0f - glm::vec3(140.0f, 20.0f, 20.0f)), glm::vec3(1.5f)));
  EXPECT_EQ(redLeft, 0);
  const Foreground tet = foreground(model);
  EXPECT_GT(tet.count, 512 * 512 / 20);  // framed: the bounding box fills the view
  // Its bounding box is framed (centred, 90% of the view): the tetrahedron inside spans most
  // of the width and stays in the window.
  EXPECT_GT(tet.maxX - tet.minX, 512 * 0.6);
  EXPECT_GT(tet.minX, 0);
  EXPECT_LT(tet.maxX, 511);
}

// Saving the scene file reloads it and keeps the camera.
TEST(Viewer, AModelsWarningsShowInTheWindow) {
  // What the file asks for that is not rendered is named in the window, not only on stderr:
  // an amber strip (no error) with the import warnings, until dismissed.
  test::TempDir dir;
  test::writeTextFile(dir / "tet.obj",
                      "mtllib nothere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                      "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  Viewer v({"--width", "512", "--height", "512"}, dir / "tet.obj");
  ASSERT_TRUE(waitFor([&] { return v.log().find("tet.obj (4 triangles)") != std::string::npos; }, 10.0)) << v.log();
  EXPECT_NE(v.log().find("material library 'nothere.mtl' not found"), std::string::npos) << v.log();
  const Image shot = v.screenshot();
  int amber = 0, red = 0;  // ImVec4(0.35, 0.25, 0.05) and the errors' (0.55, 0.08, 0.08), as ImGui rounds them
  for (const glm::vec4& p : shot.pixels()) {
    const glm::vec3 c = glm::vec3(p) * 255.0f;
    amber += glm::all(glm::lessThan(glm::abs(c - glm::vec3(89.0f, 64.0f, 13.0f)), glm::vec3(1.5f)));
    red += glm::all(glm::lessThan(glm::abs(c - glm::vec3(140.0f, 20.0f, 20.0f)), glm::vec3(1.5f)));
  }
  EXPECT_GT(amber, 2000);
  EXPECT_EQ(red, 0);
  EXPECT_TRUE(v.alive());
}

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

// The watched file becomes 100,000 levels of nested arrays (a 200 kB file; the message
// used to dump the value and overflow the stack): the error shows, the viewer lives on with
// the scene it had, and loads the file again once it is fixed.
TEST(Viewer, AWatchedFileNestedTooDeeplyIsAnErrorNotACrash) {
  test::TempDir dir;
  const fs::path file = writeScene(dir, scene::sphereScene());
  Viewer v({"--width", "512", "--height", "512"}, file);
  const int sphereTop = foreground(v.screenshot(), 0, 0, 512, 380).count;  // above the error area
  test::writeTextFile(file, "{\"camera\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
  ASSERT_TRUE(waitFor([&] { return v.log().find("nested deeper than 32 levels") != std::string::npos; }, 10.0))
      << v.log();
  EXPECT_LT(v.log().size(), 4000u) << "the message quotes a short excerpt";
  EXPECT_TRUE(v.alive());
  EXPECT_GT(sphereTop, 1000);
  EXPECT_EQ(foreground(v.screenshot(), 0, 0, 512, 380).count, sphereTop) << "the scene it had stays";
  writeScene(dir, scene::cubeScene());
  ASSERT_TRUE(waitFor([&] { return v.log().find("(12 triangles)") != std::string::npos; }, 10.0)) << v.log();
  EXPECT_TRUE(v.alive());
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

// --backend cpu: the CPU backend's frames through a texture, MSAA 8x (which llvmpipe does not
// offer), as `shadelab render --backend cpu` makes them; the window shows the same bytes.
// The scene has a point light in view: light gizmos are off by default, so nothing is drawn
// over the render.
TEST(Viewer, CpuBackendShowsTheCpuRenderersFrames) {
  test::TempDir dir;
  scene::Scene s = scene::sphereScene();
  scene::Light inView;
  inView.type = shading::LIGHT_POINT;
  inView.position = {0.9f, 0.9f, 1.2f};
  inView.intensity = 0.3f;
  s.lights.push_back(inView);
  s.render.samples = 8;
  Viewer v({"--width", "512", "--height", "512", "--backend", "cpu", "--samples", "8"}, writeScene(dir, s));
  const char* keys[] = {"1", "3"};
  const scene::Shading shadings[] = {scene::Shading::Flat, scene::Shading::Phong};
  for (int i = 0; i < 2; ++i) {
    const Image shot = v.screenshot(keys[i]);
    ASSERT_EQ(shot.width(), 512);
    EXPECT_EQ(test::compareImages(v.xScreenshot(), shot, 0.5 / 255.0).fractionWithin, 1.0) << keys[i];
    const Image ref = renderEncoded(s, shadings[i], render::BackendKind::Cpu);
    const test::ImageDiff d = test::compareImages(shot, ref, 1.5 / 255.0);
    EXPECT_GT(d.fractionWithin, 0.999) << keys[i] << "; the viewer said: " << v.log();
    EXPECT_LT(d.meanAbs, 0.5 / 255.0) << keys[i];
    // Not vacuous: eight samples are not one (the silhouette's pixels differ).
    scene::Scene one = s;
    one.render.samples = 1;
    EXPECT_LT(test::compareImages(shot, renderEncoded(one, shadings[i], render::BackendKind::Cpu), 1.5 / 255.0)
                  .fractionWithin,
              0.999);
  }
  EXPECT_EQ(v.log().find("samples"), std::string::npos) << v.log();  // 8 is allowed: no message
}

// The wireframe over the CPU backend's frames is hidden where the surface hides it, as over
// GL's: the overlay draws the scene's depth first (OverlayRenderer::drawDepth). The wire's
// pixels on both backends are nearly the same set; without the depth, the sphere's back
// edges would show through and double it.
TEST(Viewer, CpuBackendWireframeIsHiddenLikeGls) {
  test::TempDir dir;
  const fs::path file = writeScene(dir, scene::sphereScene());
  std::vector<bool> masks[2];
  int counts[2] = {0, 0};
  for (int b = 0; b < 2; ++b) {
    Viewer v({"--width", "512", "--height", "512", "--samples", "1", "--backend", b == 0 ? "gl" : "cpu"}, file);
    const Image plain = v.screenshot();
    const Image wired = v.screenshot("w");
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 512; ++x) {
        const bool wire = glm::length(wired.rgb(x, y) - plain.rgb(x, y)) > 0.05f;
        masks[b].push_back(wire);
        counts[b] += wire;
      }
  }
  int both = 0, either = 0;
  for (std::size_t i = 0; i < masks[0].size(); ++i) {
    both += masks[0][i] && masks[1][i];
    either += masks[0][i] || masks[1][i];
  }
  std::printf("wire pixels: gl %d, cpu %d, intersection over union %.4f\n", counts[0], counts[1],
              double(both) / either);
  EXPECT_GT(counts[0], 2000);
  EXPECT_GT(double(both) / double(either), 0.95);
}

// The viewer draws until the UI has settled: a section opened with one click (and the mouse
// left where it is) is shown whole, as it is after moving the mouse draws more frames.
TEST(Viewer, RedrawsUntilTheUiHasSettled) {
  test::TempDir dir;
  Viewer v({"--width", "800", "--height", "600"}, writeScene(dir, scene::Scene{}));  // nothing: a black window
  v.screenshot("h");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // settled
  const Image before = v.xScreenshot();
  // The panel's column at x = 340: its background is not black, its section headers blue.
  auto panelBottom = [](const Image& img) {
    int bottom = -1;
    for (int y = 0; y < img.height(); ++y)
      if (std::max({img.rgb(340, y).x, img.rgb(340, y).y, img.rgb(340, y).z}) > 2.0f / 255.0f) bottom = y;
    return bottom;
  };
  std::vector<std::pair<int, int>> headers;  // first and last row of each
  for (int y = 0; y < before.height(); ++y) {
    const glm::vec3 c = before.rgb(340, y);
    if (c.z <= c.x + 20.0f / 255.0f) continue;
    if (!headers.empty() && headers.back().second == y - 1) headers.back().second = y;
    else headers.push_back({y, y});
  }
  ASSERT_GE(headers.size(), 5u) << "the panel's section headers";
  // View, the single view's shading, then Overlays (collapsed): open it with one click.
  if (headers.front().first == 0) headers.erase(headers.begin());  // the title bar
  const int overlays = (headers[2].first + headers[2].second) / 2;
  // A quick click (press and release in one batch of events), as a mouse gives.
  xdotool("mousemove --sync 100 " + std::to_string(overlays) + " click 1");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const Image opened = v.xScreenshot();
  // Frames drawn for a motion that ends where the pointer was (the header stays hovered).
  xdotool("mousemove --sync 101 " + std::to_string(overlays) + " mousemove --sync 100 " + std::to_string(overlays));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const Image moved = v.xScreenshot();
  EXPECT_GT(panelBottom(opened), panelBottom(before) + 60) << "the section did not open";
  EXPECT_EQ(panelBottom(opened), panelBottom(moved));
  // Below the frame times (which change from frame to frame), the same pixels.
  const test::ImageDiff d =
      test::compareImages(crop(opened, 0, 100, 360, 500), crop(moved, 0, 100, 360, 500), 0.5 / 255.0);
  EXPECT_EQ(d.fractionWithin, 1.0);
}

// The panel moves with its title bar and collapses to it with the arrow, as ImGui windows do.
TEST(Viewer, ThePanelMovesAndCollapses) {
  test::TempDir dir;
  scene::Scene grey;  // nothing but the background, which the panel differs from everywhere
  grey.render.background = glm::vec3(0.3f);
  Viewer v({"--width", "800", "--height", "600"}, writeScene(dir, grey));
  v.screenshot("h");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // ImGui shows a new window a frame late
  const Image start = v.xScreenshot();
  const glm::vec3 background = start.rgb(790, 590);
  auto shown = [&](const Image& img, int x, int y) { return glm::length(img.rgb(x, y) - background) > 2.0f / 255.0f; };
  EXPECT_TRUE(shown(start, 200, 100));
  EXPECT_FALSE(shown(start, 500, 300));
  slowDrag(150, 8, 450, 208);  // by the title bar: 300 right, 200 down
  const Image moved = v.screenshot();
  EXPECT_FALSE(shown(moved, 200, 100)) << "the panel stayed";
  EXPECT_TRUE(shown(moved, 500, 300)) << "the panel is not where it was dragged";
  // The collapse arrow at the title bar's left end.
  slowClick(310, 208);
  const Image collapsed = v.screenshot();
  EXPECT_TRUE(shown(collapsed, 400, 208)) << "the title bar stays";
  EXPECT_FALSE(shown(collapsed, 500, 300)) << "the panel did not collapse";
}

// At 1280 x 720 with three views each column is 426 or 427 pixels wide, far narrower than
// the 4:3 the default scene is framed for: each view widens its field of view to keep the
// framed width (fitToAspect), so both objects are whole, and each is the headless render
// with that camera at its size.
TEST(Viewer, TheSplitViewFitsTheDefaultWindow) {
  test::TempDir dir;
  const scene::Scene s = scene::defaultScene();
  Viewer v({"--width", "1280", "--height", "720", "--split", "3"}, writeScene(dir, s));
  const Image shot = v.screenshot();
  ASSERT_EQ(shot.width(), 1280);
  // The viewer's camera: the orbit camera of the scene's, knowing the scene's radius.
  const scene::PreparedScene prepared = scene::prepareScene(s);
  const geometry::Bounds bounds = scene::worldBounds(prepared);
  OrbitCamera orbit(s.camera);
  orbit.setSceneRadius(std::max(0.5f * glm::length(bounds.extent()), 1e-4f));
  const scene::Shading shadings[] = {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong};
  const std::vector<ViewRect> rects = layoutViewports(3, 1280, 720);
  for (int i = 0; i < 3; ++i) {
    const ViewRect& r = rects[std::size_t(i)];
    const Image column = crop(shot, r.x, 0, r.width, 720);
    // Nothing lit at the sides (inside the frame lines; the labels sit at the bottom).
    const Foreground f = foreground(column, 4, 4, r.width - 4, 720 - 60);
    EXPECT_GT(f.minX, 10) << "viewport " << i;
    EXPECT_LT(f.maxX, r.width - 10) << "viewport " << i;
    scene::Scene fitted = s;
    fitted.camera = fitToAspect(orbit.camera(), 640.0f / 480.0f, r.aspect());
    fitted.render.width = r.width;
    fitted.render.height = 720;
    const Image ref = renderEncoded(fitted, shadings[i]);
    const test::ImageDiff d =
        test::compareImages(crop(column, 2, 2, r.width - 4, 650), crop(ref, 2, 2, r.width - 4, 650), 1.5 / 255.0);
    EXPECT_GT(d.fractionWithin, 0.999) << "viewport " << i;
    // Not vacuous: the scene's own camera at this aspect cuts the objects at the sides.
    scene::Scene unfitted = fitted;
    unfitted.camera = orbit.camera();
    const Foreground cut = foreground(renderEncoded(unfitted, shadings[i]), 0, 0, r.width, 720);
    EXPECT_TRUE(cut.minX == 0 || cut.maxX == r.width - 1) << "viewport " << i;
  }
}

// Ctrl+S writes the edited scene over the opened file: the orbit and the shading key are in
// it, and a viewer opened on the saved file shows the same picture, to the byte.
TEST(Viewer, CtrlSSavesTheSceneAndItReloadsEqual) {
  test::TempDir dir;
  const scene::Scene s = scene::defaultScene();
  const fs::path file = writeScene(dir, s);
  Image edited;
  {
    Viewer v({"--width", "640", "--height", "480"}, file);
    drag(320, 240, 380, 240);  // an eighth of the height: 45 degrees
    edited = v.screenshot("1");
    xdotool("key ctrl+s");
    ASSERT_TRUE(waitFor([&] { return v.log().find("saved " + file.string()) != std::string::npos; }, 10.0)) << v.log();
  }
  const scene::Scene saved = scene::loadSceneFile(file);
  EXPECT_EQ(saved.render.shading, scene::Shading::Flat);
  OrbitCamera orbit(s.camera);
  const geometry::Bounds bounds = scene::worldBounds(scene::prepareScene(s));
  orbit.setSceneRadius(std::max(0.5f * glm::length(bounds.extent()), 1e-4f));
  orbit.orbit(60.0f, 0.0f, 480.0f);
  EXPECT_LT(glm::length(saved.camera.position - orbit.camera().position), 1e-4f);
  EXPECT_GT(glm::length(saved.camera.position - s.camera.position), 1.0f);  // it moved
  {
    Viewer again({"--width", "640", "--height", "480"}, file);  // (one viewer window at a time)
    EXPECT_EQ(test::compareImages(again.screenshot(), edited, 0.5 / 255.0).fractionWithin, 1.0);
    // A file being edited elsewhere that does not load is not written over.
    test::writeTextFile(file, "{ \"camera\": ");
    ASSERT_TRUE(waitFor([&] { return again.log().find("reloading") != std::string::npos; }, 10.0)) << again.log();
    again.screenshot();
    xdotool("key ctrl+s");
    ASSERT_TRUE(waitFor([&] { return again.log().find("not saved: " + file.string()) != std::string::npos; }, 10.0))
        << again.log();
    std::ifstream in(file);
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()), "{ \"camera\": ");
  }
  // A model is saved beside it as MODEL.scene.json, which is then the viewer's file.
  test::writeTextFile(dir / "tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  Viewer model({"--width", "320", "--height", "240"}, dir / "tet.obj");
  model.screenshot();
  xdotool("key ctrl+s");
  const fs::path next = dir / "tet.scene.json";
  ASSERT_TRUE(waitFor([&] { return model.log().find("saved " + next.string()) != std::string::npos; }, 10.0))
      << model.log();
  const test::CommandResult r =
      test::runShadelab("render " + next.string() + " --width 32 --height 24 -o " + (dir / "tet.png").string());
  EXPECT_EQ(r.exitCode, 0) << r.output;
}

// The loader's warnings (an OBJ whose material library is missing) are shown in the window,
// on the messages area's amber, and printed once.
TEST(Viewer, LoaderWarningsShowInTheWindow) {
  test::TempDir dir;
  test::writeTextFile(dir / "tet.obj",
                      "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  Viewer v({"--width", "640", "--height", "480"}, dir / "tet.obj");
  const Image shot = v.screenshot();
  int amber = 0;  // ImVec4(0.35, 0.25, 0.05) as ImGui rounds it
  for (const glm::vec4& p : shot.pixels())
    amber += glm::all(glm::lessThan(glm::abs(glm::vec3(p) * 255.0f - glm::vec3(89.0f, 64.0f, 13.0f)), glm::vec3(1.5f)));
  EXPECT_GT(amber, 2000);
  const std::string warning = "material library 'gone.mtl' not found";
  const std::string log = v.log();
  ASSERT_NE(log.find(warning), std::string::npos) << log;
  EXPECT_EQ(log.find(warning, log.find(warning) + 1), std::string::npos) << "printed twice: " << log;
}

// Environment lighting in the viewer (E, [ ], B, a dropped map). The scenes: a sphere of
// radius 1 at the origin, seen along -Z by an orthographic camera showing [-1.2, 1.2]
// vertically, so that its point (x, y) is at pixel (size (0.5 + x / 2.4), size (0.5 - y / 2.4))
// and the view vector is +Z everywhere; no lights, unless added.
scene::Scene orthographicSphere(const scene::Material& material, int size) {
  scene::Scene s;
  s.render.width = s.render.height = size;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 0.0f, 5.0f};
  s.camera.height = 2.4f;
  s.materials["m"] = material;
  scene::Object o;
  o.name = "sphere";
  scene::PrimitiveSpec p;
  p.primitive = "uv-sphere";
  p.stacks = 64;
  p.slices = 128;
  o.mesh = p;
  o.material = "m";
  s.objects.push_back(o);
  return s;
}

scene::Material metal(float roughness) {
  scene::Material m;
  m.model = shading::MODEL_COOK_TORRANCE;
  m.baseColor = glm::vec3(0.9f);
  m.metallic = 1.0f;
  m.roughness = roughness;
  return m;
}

// The linear radiance shown in the 3 x 3 pixels about pixel (x, y) of a screenshot (decoded from sRGB).
glm::vec3 linearAt(const Image& shot, int x, int y) {
  glm::vec3 sum(0.0f);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) sum += srgbDecode(shot.rgb(x + dx, y + dy));
  return sum / 9.0f;
}

int countNear(const Image& shot, glm::vec3 color255) {
  int n = 0;
  for (const glm::vec4& p : shot.pixels())
    n += glm::all(glm::lessThan(glm::abs(glm::vec3(p) * 255.0f - color255), glm::vec3(1.5f)));
  return n;
}
int redPixels(const Image& shot) { return countNear(shot, {140.0f, 20.0f, 20.0f}); }  // the error area's

std::string repeated(const std::string& key, int times) {
  std::string keys;
  for (int i = 0; i < times; ++i) keys += (i ? " " : "") + key;
  return keys;
}

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// E chooses the studio preset: the centre of a smooth metal sphere seen from below, black
// under a light from the side, shows the studio's floor. Predicted independently: the exact
// reflected radiance at n = v (the centre), the integral over the map of L(l) f(l, v) (n.l)
// with glTF Appendix B's metal BRDF (tests/support/shading_reference.h), summed over the
// studio's texels (4 x 4 directions each). At normal view the split sum's n = v assumption
// is exact, and the floor is uniform (0.2) for 45 degrees about the nadir, far wider than the
// lobe, so the prefiltering's approximations do not show: within 2 % and one 8-bit step.
// (Seen from +Z the centre reflects the wall next to the key softbox's corner, where the
// split sum's levels read 11 % above the exact answer: the lab's business, not the viewer's.)
// The same on both backends.
glm::dvec3 studioReflectedAtNormalView(const scene::Material& m, glm::dvec3 n) {
  const environment::EquirectMap studio = environment::studioEnvironment();
  glm::dvec3 sum(0.0);
  for (int y = 0; y < studio.height; ++y) {
    const double omega = environment::texelSolidAngle(studio, y) / 16.0;
    for (int x = 0; x < studio.width; ++x)
      for (int k = 0; k < 16; ++k) {
        const float u = (float(x) + (float(k % 4) + 0.5f) / 4.0f) / float(studio.width);
        const float v = 1.0f - (float(y) + (float(k / 4) + 0.5f) / 4.0f) / float(studio.height);
        const glm::dvec3 l(environment::equirectDirection(u, v));
        if (glm::dot(n, l) <= 0.0) continue;
        sum += glm::dvec3(studio.at(x, y)) * omega * glm::dot(n, l) *
               test::gltfMetallicRoughnessBrdf(glm::dvec3(m.baseColor), m.metallic, m.roughness, n, l, n);
      }
  }
  return sum;
}

TEST(Viewer, TheStudioPresetLightsAMetalSphere) {
  const glm::dvec3 predicted = studioReflectedAtNormalView(metal(0.2f), {0.0, -1.0, 0.0});
  ASSERT_GT(predicted.x, 0.1);
  test::TempDir dir;
  scene::Scene s = orthographicSphere(metal(0.2f), 256);
  s.camera.position = {0.0f, -5.0f, 0.0f};
  s.camera.up = {0.0f, 0.0f, 1.0f};
  scene::Light side;
  side.type = shading::LIGHT_DIRECTIONAL;
  side.direction = {1.0f, 0.0f, 0.0f};  // from -X, grazing the centre (n = -Y)
  s.lights.push_back(side);
  const fs::path file = writeScene(dir, s);
  for (const char* backend : {"gl", "cpu"}) {
    Viewer v({"--width", "256", "--height", "256", "--backend", backend}, file);
    const glm::vec3 before = linearAt(v.screenshot(), 128, 128);
    EXPECT_LT(std::max({before.x, before.y, before.z}), 0.01f) << backend;
    const Image shot = v.screenshot("e");
    ASSERT_TRUE(
        waitFor([&] { return v.log().find("environment preset 'studio' (512 x 256)") != std::string::npos; }, 5.0))
        << v.log();
    const glm::vec3 centre = linearAt(shot, 128, 128);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(centre[c], predicted[c], 0.02 * predicted[c] + 1.0 / 255.0) << backend << " channel " << c;
    std::printf("%s: centre before %.4f, with the studio %.4f %.4f %.4f (predicted %.4f %.4f %.4f)\n", backend,
                before.x, centre.x, centre.y, centre.z, predicted.x, predicted.y, predicted.z);
    // E again: the uniform preset, the white furnace: the centre reflects F0 (A + B) = 0.9 x
    // [0.9, 1] of radiance 1, the background (the map, orthographic: one direction) 1.
    const Image furnace = v.screenshot("e");
    const glm::vec3 f = linearAt(furnace, 128, 128);
    EXPECT_GE(f.x, 0.81f - 2.0f / 255.0f) << backend;
    EXPECT_LE(f.x, 0.9f + 2.0f / 255.0f) << backend;
    EXPECT_EQ(glm::vec3(furnace.rgb(2, 2)), glm::vec3(1.0f)) << backend;
    // E again: none (no file was used), as at first.
    EXPECT_LT(linearAt(v.screenshot("e"), 128, 128).x, 0.01f) << backend;
    EXPECT_TRUE(v.alive());
  }
}

// A small map written here, dropped on the window, lights the scene: a constant radiance L
// (exact in RGBE: 0.5, 0.25, 0.125) on a white Lambert sphere reflects 0.8 L at every normal
// (the white furnace), and the background shows L; Ctrl+S writes the environment light with
// the map's file, and the scene opened before is kept.
TEST(Viewer, ADroppedMapBecomesTheEnvironment) {
  test::TempDir dir;
  const glm::vec3 radiance(0.5f, 0.25f, 0.125f);
  writeHdr(dir / "constant.hdr", Image(32, 16, glm::vec4(radiance, 1.0f)));
  scene::Material lambert;
  lambert.model = shading::MODEL_LAMBERT;
  lambert.diffuse = glm::vec3(0.8f);
  const fs::path file = writeScene(dir, orthographicSphere(lambert, 256));
  Viewer v({"--width", "256", "--height", "256"}, file);
  EXPECT_LT(linearAt(v.screenshot(), 128, 128).x, 0.5f / 255.0f);
  const std::string map = (dir / "constant.hdr").string();
  ASSERT_EQ(testing::dropFile(XServer::shared().display(), std::stoul(v.window()), map, 10.0), "");
  ASSERT_TRUE(waitFor([&] { return v.log().find("environment " + map + " (32 x 16)") != std::string::npos; }, 10.0))
      << v.log();
  const Image shot = v.screenshot();
  const glm::vec3 expected = 0.8f * radiance;
  for (const auto& [x, y] : {std::pair{128, 128}, std::pair{90, 160}, std::pair{200, 100}}) {
    const glm::vec3 c = glm::vec3(shot.rgb(x, y));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], srgbEncode(expected[k]), 1.5f / 255.0f) << x << ", " << y;
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(shot.rgb(3, 3)[k], srgbEncode(radiance[k]), 1.0f / 255.0f);
  // B hides the background: the scene's (black) again.
  EXPECT_EQ(glm::vec3(v.screenshot("b").rgb(3, 3)), glm::vec3(0.0f));
  xdotool("key ctrl+s");
  ASSERT_TRUE(waitFor([&] { return v.log().find("saved " + file.string()) != std::string::npos; }, 10.0)) << v.log();
  const scene::Scene saved = scene::loadSceneFile(file);
  ASSERT_EQ(saved.lights.size(), 1u);
  EXPECT_EQ(saved.lights[0].type, shading::LIGHT_ENVIRONMENT);
  EXPECT_EQ(saved.lights[0].file, dir / "constant.hdr");
  EXPECT_FALSE(saved.lights[0].background);
  EXPECT_EQ(saved.objects.size(), 1u);
}

// A bad map dropped (truncated; not a map at all): the error area names the file and the
// reason, the environment shown stays (the picture above the error area is the same, to the
// byte), and the viewer lives on.
TEST(Viewer, ABadDroppedMapIsReportedAndTheEnvironmentStays) {
  test::TempDir dir;
  scene::Scene s = orthographicSphere(metal(0.3f), 512);
  scene::Light studio;
  studio.type = shading::LIGHT_ENVIRONMENT;
  studio.preset = "studio";
  s.lights.push_back(studio);
  const fs::path file = writeScene(dir, s);
  writeHdr(dir / "truncated.hdr", Image(64, 32, glm::vec4(1.0f)));
  std::string bytes = readBytes(dir / "truncated.hdr");
  test::writeTextFile(dir / "truncated.hdr", bytes.substr(0, bytes.size() / 2));
  test::writeTextFile(dir / "notes.exr", "these are notes, not an OpenEXR image\n");
  Viewer v({"--width", "512", "--height", "512"}, file);
  const Image before = v.screenshot();
  EXPECT_GT(linearAt(before, 256, 256).x, 0.1f);  // lit by the studio
  const struct {
    std::string name, reason;
  } bad[] = {{"truncated.hdr", "truncated"}, {"notes.exr", "notes.exr: is neither a Radiance .hdr"}};
  for (const auto& b : bad) {
    const std::string path = (dir / b.name).string();
    ASSERT_EQ(testing::dropFile(XServer::shared().display(), std::stoul(v.window()), path, 10.0), "");
    ASSERT_TRUE(waitFor(
        [&] {
          return v.log().find("the environment stays preset 'studio'") != std::string::npos &&
                 v.log().rfind(path) != std::string::npos;
        },
        10.0))
        << v.log();
    const std::string log = v.log();
    EXPECT_NE(log.find(b.reason), std::string::npos) << log;
    // The error area is an ImGui window, hidden on the frame it first appears in.
    EXPECT_TRUE(waitFor([&] { return redPixels(v.xScreenshot()) > 2000; }, 10.0)) << b.name;
    const Image after = v.screenshot();
    EXPECT_GT(redPixels(after), 2000) << b.name;
    EXPECT_EQ(
        test::compareImages(crop(after, 0, 0, 512, 300), crop(before, 0, 0, 512, 300), 0.5 / 255.0).fractionWithin, 1.0)
        << b.name;
    EXPECT_TRUE(v.alive());
  }
}

// The environment's rotation: one bright patch of the map at +X (u = 0.5, v = 0.5), seen in a
// mirror-like sphere from +Z, is reflected where the normal halves +X and the view, at
// x = sin 45 = 0.707 right of the centre. The map direction d shows at Ry(rotation) d, so
// ] twelve times (180 degrees) moves it to x = -0.707, six more (270 = -90) to +Z, the centre.
// The map file is removed once it is loaded: turning reads no file (nothing is prefiltered
// again). Ctrl+S keeps the rotation, and the saved scene shows the same picture.
TEST(Viewer, RotatingTheEnvironmentMovesItsReflection) {
  test::TempDir dir;
  Image spot(64, 32, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
  for (int y = 15; y <= 16; ++y)
    for (int x = 31; x <= 32; ++x) spot.at(x, y) = glm::vec4(64.0f, 64.0f, 64.0f, 1.0f);
  writeHdr(dir / "spot.hdr", spot);
  const std::string spotBytes = readBytes(dir / "spot.hdr");
  scene::Scene s = orthographicSphere(metal(0.05f), 256);
  scene::Light env;
  env.type = shading::LIGHT_ENVIRONMENT;
  env.file = dir / "spot.hdr";
  env.background = false;
  s.lights.push_back(env);
  const fs::path file = writeScene(dir, s);
  // The bright pixels' centroid on the sphere, in units of its radius (y up).
  auto reflection = [](const Image& img) {
    double sx = 0.0, sy = 0.0;
    int n = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x)
        if (img.rgb(x, y).x > 0.5f) {
          sx += x + 0.5;
          sy += y + 0.5;
          ++n;
        }
    if (n == 0) return glm::dvec3(0.0, 0.0, 0.0);
    return glm::dvec3((sx / n / 256.0 - 0.5) * 2.4, (0.5 - sy / n / 256.0) * 2.4, double(n));
  };
  Image turned;
  {
    Viewer v({"--width", "256", "--height", "256"}, file);
    const glm::dvec3 at0 = reflection(v.screenshot());
    fs::remove(dir / "spot.hdr");
    const glm::dvec3 at180 = reflection(v.screenshot(repeated("bracketright", 12)));
    turned = v.screenshot(repeated("bracketright", 6));
    const glm::dvec3 at270 = reflection(turned);
    std::printf(
        "reflection of the spot: rotation 0 at (%.3f, %.3f), 180 at (%.3f, %.3f), 270 at (%.3f, %.3f); %.0f %.0f %.0f "
        "pixels\n",
        at0.x, at0.y, at180.x, at180.y, at270.x, at270.y, at0.z, at180.z, at270.z);
    for (const glm::dvec3& r : {at0, at180, at270}) {
      EXPECT_GT(r.z, 20.0);
      EXPECT_NEAR(r.y, 0.0, 0.03);
    }
    EXPECT_NEAR(at0.x, std::sqrt(0.5), 0.04);
    EXPECT_NEAR(at180.x, -std::sqrt(0.5), 0.04);
    EXPECT_NEAR(at270.x, 0.0, 0.03);
    EXPECT_EQ(redPixels(turned), 0) << v.log();
    xdotool("key ctrl+s");
    ASSERT_TRUE(waitFor([&] { return v.log().find("saved " + file.string()) != std::string::npos; }, 10.0)) << v.log();
  }
  const scene::Scene saved = scene::loadSceneFile(file);
  ASSERT_EQ(saved.lights.size(), 1u);
  EXPECT_EQ(saved.lights[0].rotation, -90.0f);
  test::writeTextFile(dir / "spot.hdr", spotBytes);
  Viewer again({"--width", "256", "--height", "256"}, file);
  EXPECT_EQ(test::compareImages(again.screenshot(), turned, 0.5 / 255.0).fractionWithin, 1.0);
}

// The panel's Environment section: its path field takes a typed path (keys go to the field
// while it is typed in, so the letters of the path are no shortcuts) and Enter loads it.
TEST(Viewer, TheEnvironmentPathFieldLoadsATypedMap) {
  test::TempDir dir;
  const glm::vec3 radiance(0.5f, 0.25f, 0.125f);
  writeHdr(dir / "typed.hdr", Image(32, 16, glm::vec4(radiance, 1.0f)));
  scene::Material lambert;
  lambert.model = shading::MODEL_LAMBERT;
  lambert.diffuse = glm::vec3(0.8f);
  scene::Scene s = orthographicSphere(lambert, 512);
  Viewer v({"--width", "800", "--height", "600"}, writeScene(dir, s));
  v.screenshot("h");
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));    // ImGui shows a new window a frame late
  auto blueRuns = [](const Image& img, int x, int from, int to) {  // headers and fields: blue over the panel
    std::vector<std::pair<int, int>> runs;
    for (int y = from; y < to; ++y) {
      const glm::vec3 c = img.rgb(x, y);
      if (c.z <= c.x + 20.0f / 255.0f) continue;
      if (!runs.empty() && runs.back().second == y - 1) runs.back().second = y;
      else runs.push_back({y, y});
    }
    return runs;
  };
  const Image panel = v.xScreenshot();
  // At x = 340 only the section headers reach (fields end at 65 % of the panel's width): View,
  // shading, Overlays, Materials, Environment, Lights, Keys, below the title bar.
  std::vector<std::pair<int, int>> headers = blueRuns(panel, 340, 0, panel.height());
  if (!headers.empty() && headers.front().first == 0) headers.erase(headers.begin());
  ASSERT_GE(headers.size(), 7u);
  slowClick(100, (headers[4].first + headers[4].second) / 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const Image opened = v.xScreenshot();
  const std::vector<std::pair<int, int>> below = blueRuns(opened, 100, headers[4].second + 2, opened.height());
  ASSERT_GE(below.size(), 2u);  // the environment combo, then the path field
  slowClick(100, (below[1].first + below[1].second) / 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string path = (dir / "typed.hdr").string();
  xdotool("type --delay 30 '" + path + "'");
  // Held for a few frames: Debian's ImGui (1.86) reads keys' state once per frame, so a press
  // and release between two frames would be no Enter at all.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  xdotool("keydown Return");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  xdotool("keyup Return");
  ASSERT_TRUE(waitFor([&] { return v.log().find("environment " + path + " (32 x 16)") != std::string::npos; }, 10.0))
      << v.log();
  const std::string log = v.log();
  EXPECT_EQ(log.find("wrote", log.find("wrote") + 1), std::string::npos)
      << "a letter of the path was taken as P: " << log;
  // A click outside the panel ends the typing (a click without motion does not orbit); then
  // the panel away: the sphere's centre, the white furnace's 0.8 L.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  slowClick(700, 550);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const Image shot = v.screenshot("h");
  const glm::vec3 c = glm::vec3(shot.rgb(400, 300));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], srgbEncode(0.8f * radiance[k]), 1.5f / 255.0f);
}

// More samples than the driver allows: the window says what it allows and names the CPU
// backend, and shows what it can.
TEST(Viewer, TooManySamplesSaysWhatTheDriverAllows) {
  test::TempDir dir;
  const test::CommandResult info = test::runShadelab("info");
  if (info.output.find("max MSAA:       8") != std::string::npos ||
      info.output.find("max MSAA:       16") != std::string::npos)
    GTEST_SKIP() << "this driver allows 8 samples";
  Viewer v({"--width", "320", "--height", "240", "--samples", "8"}, writeScene(dir, scene::sphereScene()));
  v.screenshot();
  EXPECT_NE(v.log().find("--samples 8: this OpenGL implementation"), std::string::npos) << v.log();
  EXPECT_NE(v.log().find("--backend cpu"), std::string::npos) << v.log();
}

}  // namespace
}  // namespace shadelab::viewer
