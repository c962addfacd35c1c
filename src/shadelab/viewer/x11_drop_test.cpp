// A minimal XDND drag source (freedesktop.org XDND protocol, version 5), for the viewer
// tests: it drops a file on a window the way a file manager does, through the X server.
// libX11 is opened at run time so that the test binary needs no extra link flags.
#include <dlfcn.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

#include <X11/Xatom.h>
#include <X11/Xlib.h>

namespace shadelab::viewer::testing {

namespace {

struct Xlib {
  void* handle = nullptr;
  decltype(&::XOpenDisplay) openDisplay = nullptr;
  decltype(&::XCloseDisplay) closeDisplay = nullptr;
  decltype(&::XDefaultRootWindow) defaultRootWindow = nullptr;
  decltype(&::XCreateSimpleWindow) createSimpleWindow = nullptr;
  decltype(&::XDestroyWindow) destroyWindow = nullptr;
  decltype(&::XInternAtom) internAtom = nullptr;
  decltype(&::XSetSelectionOwner) setSelectionOwner = nullptr;
  decltype(&::XSendEvent) sendEvent = nullptr;
  decltype(&::XChangeProperty) changeProperty = nullptr;
  decltype(&::XFlush) flush = nullptr;
  decltype(&::XPending) pending = nullptr;
  decltype(&::XNextEvent) nextEvent = nullptr;

  Xlib() {
    handle = dlopen("libX11.so.6", RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw std::runtime_error(std::string("dropFile(): cannot open libX11.so.6: ") + dlerror());
    load(openDisplay, "XOpenDisplay");
    load(closeDisplay, "XCloseDisplay");
    load(defaultRootWindow, "XDefaultRootWindow");
    load(createSimpleWindow, "XCreateSimpleWindow");
    load(destroyWindow, "XDestroyWindow");
    load(internAtom, "XInternAtom");
    load(setSelectionOwner, "XSetSelectionOwner");
    load(sendEvent, "XSendEvent");
    load(changeProperty, "XChangeProperty");
    load(flush, "XFlush");
    load(pending, "XPending");
    load(nextEvent, "XNextEvent");
  }
  ~Xlib() { dlclose(handle); }
  template <typename F>
  void load(F& f, const char* name) {
    f = reinterpret_cast<F>(dlsym(handle, name));
    if (!f) throw std::runtime_error(std::string("dropFile(): libX11 lacks ") + name);
  }
};

}  // namespace

// Drops `path` (as a file:// URI) on the window `target` of `display`. Returns "" once the
// target has taken the data and sent XdndFinished, otherwise what did not happen in time.
std::string dropFile(const std::string& display, unsigned long target, const std::string& path, double timeoutSeconds) {
  Xlib x;
  Display* d = x.openDisplay(display.c_str());
  if (!d) return "cannot open display " + display;
  const Window root = x.defaultRootWindow(d);
  const Window source = x.createSimpleWindow(d, root, 0, 0, 1, 1, 0, 0, 0);
  auto atom = [&](const char* name) { return x.internAtom(d, name, False); };
  const Atom enter = atom("XdndEnter"), position = atom("XdndPosition"), status = atom("XdndStatus");
  const Atom drop = atom("XdndDrop"), finished = atom("XdndFinished"), selection = atom("XdndSelection");
  const Atom uriList = atom("text/uri-list"), copy = atom("XdndActionCopy");
  x.setSelectionOwner(d, selection, source, CurrentTime);

  auto send = [&](Atom type, long l1, long l2, long l3, long l4) {
    XEvent e{};
    e.xclient.type = ClientMessage;
    e.xclient.display = d;
    e.xclient.window = target;
    e.xclient.message_type = type;
    e.xclient.format = 32;
    e.xclient.data.l[0] = long(source);
    e.xclient.data.l[1] = l1;
    e.xclient.data.l[2] = l2;
    e.xclient.data.l[3] = l3;
    e.xclient.data.l[4] = l4;
    x.sendEvent(d, target, False, NoEventMask, &e);
    x.flush(d);
  };
  const std::string uri = "file://" + path + "\r\n";
  std::string failure = "the target sent no XdndStatus";
  bool statusSeen = false, dataSent = false, done = false;
  send(enter, 5L << 24, long(uriList), 0, 0);  // version 5, up to three types in the message
  send(position, 0, (10L << 16) | 10L, CurrentTime, long(copy));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSeconds);
  while (!done && std::chrono::steady_clock::now() < deadline) {
    if (!x.pending(d)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    XEvent e;
    x.nextEvent(d, &e);
    if (e.type == ClientMessage && e.xclient.message_type == status && !statusSeen) {
      statusSeen = true;
      failure = "the target never asked for the data";
      send(drop, 0, CurrentTime, 0, 0);
    } else if (e.type == SelectionRequest) {
      const XSelectionRequestEvent& r = e.xselectionrequest;
      x.changeProperty(d, r.requestor, r.property, r.target, 8, PropModeReplace,
                       reinterpret_cast<const unsigned char*>(uri.data()), int(uri.size()));
      XEvent n{};
      n.xselection.type = SelectionNotify;
      n.xselection.display = d;
      n.xselection.requestor = r.requestor;
      n.xselection.selection = r.selection;
      n.xselection.target = r.target;
      n.xselection.property = r.property;
      n.xselection.time = r.time;
      x.sendEvent(d, r.requestor, False, NoEventMask, &n);
      x.flush(d);
      dataSent = true;
      failure = "the target sent no XdndFinished";
    } else if (e.type == ClientMessage && e.xclient.message_type == finished && dataSent) {
      done = true;
    }
  }
  x.destroyWindow(d, source);
  x.closeDisplay(d);
  return done ? "" : failure;
}

}  // namespace shadelab::viewer::testing
