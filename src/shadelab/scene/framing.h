// Cameras chosen for a scene or model: named views and orbits, automatic framing of a
// bounding box (the Khronos glTF Sample Viewer's fit of the whole model, made exact for the
// box's projection), turntables, and the choice among a file's own cameras that the
// `--camera`, `--view`, `--orbit`, `--camera-position`, `--camera-target`, `--fov` and
// `--turntable` flags make (docs/import.md, "Cameras"). Pure math on the scene's types.
#pragma once

#include <shadelab/geometry/mesh.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

#include <glm/vec3.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::scene {

// Where a camera stands around its target, in degrees: azimuth about +y, 0 in front (+z,
// glTF's "front of the asset") and 90 on the +x side; elevation above the xz-plane, 90
// straight above.
struct Orbit {
  float azimuth = 0.0f;
  float elevation = 0.0f;
};

// The automatic view: from the front, slightly above.
inline constexpr Orbit kDefaultOrbit{0.0f, 15.0f};

// front (0, 0), back (180, 0), right (90, 0: the camera on the +x side, the side at the
// right of the front view), left (-90, 0), top (0, 90), bottom (0, -90), iso (45,
// atan(1/sqrt(2)) = 35.26: the isometric view from the front right, above).
std::optional<Orbit> namedView(std::string_view name);
std::vector<std::string_view> namedViewNames();

// The unit vector from the target toward the camera, and the camera's up: the direction of
// increasing elevation (world +y tilted toward the viewer; -z for the top view).
glm::vec3 orbitDirection(Orbit orbit);
glm::vec3 orbitUp(Orbit orbit);

struct Framing {
  Projection projection = Projection::Perspective;
  float fovY = 45.0f;  // degrees, perspective
  float aspect = 4.0f / 3.0f;
  // The part of the image the projected box spans along its limiting axis.
  float fill = 0.9f;
};

// A camera looking from `orbit` at the box (its 8 corners, projected) that spans exactly
// `fill` of the image along the axis that limits it, the projected box centred in the image.
// near and far enclose the box. Empty or zero-size bounds count as a unit cube at their
// centre (or the origin).
Camera frameBounds(const geometry::Bounds& bounds, Orbit orbit, const Framing& framing);

// `frames` cameras around the box from `start`'s azimuth in equal steps (frame i at
// start.azimuth + 360 i / frames), all at the one distance that fits the box in every frame,
// looking at the box's centre.
std::vector<Camera> frameTurntable(const geometry::Bounds& bounds, Orbit start, int frames, const Framing& framing);

// `frames` copies of `camera`, the i-th rotated by 360 i / frames degrees about the vertical
// axis through `pivot` (position, target and up turned together).
std::vector<Camera> turntable(const Camera& camera, glm::vec3 pivot, int frames);

// `camera` with the other projection, seeing the same at its target: an orthographic height
// of 2 d tan(fovY / 2) for a perspective camera at distance d from its target, and the
// reverse (the vertical field of view keeps the target plane's height, distance kept).
Camera withProjection(const Camera& camera, Projection projection);

// The world-space bounds of every draw item's positions through its worldFromObject (exact,
// not a box around boxes). Empty for a scene without items.
geometry::Bounds worldBounds(const PreparedScene& prepared);

// A camera a file defines: a glTF camera node (its world transform applied), or a scene
// file's one camera.
struct FileCamera {
  std::string name;  // the glTF camera's name, else its node's, else "camera <index>"
  int index = 0;     // in the file's `cameras` array
  Camera camera;
  // The image aspect (width / height) the file asks for: perspective aspectRatio, or
  // xmag / ymag for orthographic cameras; none: the viewport's (glTF 2.0 spec 5.12).
  std::optional<float> aspectRatio;
};

// What the camera flags ask for.
struct CameraRequest {
  // "": the first file camera, else automatic framing; "auto"; a file camera's name, or its
  // index in the file's cameras array.
  std::string camera;
  std::optional<Orbit> orbit;  // --view / --orbit: automatic framing from there
  std::optional<glm::vec3> position, target;
  std::optional<float> fovY;  // degrees
  std::optional<Projection> projection;
  int turntable = 0;  // frames around the model; 0: one image
};

// The image size the cameras are for. A chosen file camera with an aspect ratio shapes it:
// the height kept (or derived from a given width), unless both were given.
struct ImageSize {
  int width = 640;
  int height = 480;
  bool widthGiven = false;
  bool heightGiven = false;
};

// The cameras to render (one, or `turntable` frames), fitted to `bounds` where framing is
// automatic; updates `size` for a file camera's aspect ratio. Throws Error(Usage) naming the
// flag for an unknown camera name or index, a file camera combined with --view/--orbit, a
// position equal to the target, or --fov on an orthographic camera.
std::vector<Camera> resolveCameras(const CameraRequest& request, const geometry::Bounds& bounds,
                                   const std::vector<FileCamera>& fileCameras, ImageSize& size);

}  // namespace shadelab::scene
