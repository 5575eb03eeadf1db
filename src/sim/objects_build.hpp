// Private to the object library: the builder every built-in object is written with, the
// generated meshes and textures. Objects are described in lengths at scale 1 (metres); the
// builder applies ObjectOptions (scale, colour, seed) so that the recipes stay plain numbers.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "smoothbeta/sim/objects.hpp"

namespace smoothbeta::sim::internal {

using Vec3 = std::array<double, 3>;
using Rgb = std::array<double, 3>;
using Mat3 = std::array<double, 9>;  // row-major rotation

inline constexpr Mat3 kIdentity{1, 0, 0, 0, 1, 0, 0, 0, 1};
// Rotation about y taking the z axis to +x: revolved meshes lying down (pencil, bat).
inline constexpr Mat3 kZToX{0, 0, 1, 0, 1, 0, -1, 0, 0};
Mat3 rotation_y(double angle);  // radians
Mat3 multiply(const Mat3& a, const Mat3& b);
// A rotation as MuJoCo writes it: w, x, y, z. The Hamilton product a * b (b applied first).
using Quat = std::array<double, 4>;
Quat multiply(const Quat& a, const Quat& b);

// A closed triangle mesh; one texture coordinate per vertex.
struct TriMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<double, 2>> uv;
  std::vector<std::array<int, 3>> faces;  // counter-clockwise seen from outside
};

// The solid of revolution of a closed, simple profile polygon (r, z) about the z axis, with
// `segments` sides (6 gives a hexagonal prism), from angle `phase` over `sweep` radians (less
// than a full turn gives a closed sector with end caps). Points with r = 0 become poles. Faces
// are oriented outwards whatever the profile's direction. Texture coordinates are a projection
// along z (u, v from x, y), so a 2-D texture is seen undistorted from above and the sectors of
// one profile continue each other's pattern.
TriMesh revolve(std::vector<std::pair<double, double>> profile, int segments, double phase = 0.0,
                double sweep = 6.283185307179586);
void transform(TriMesh& mesh, const Mat3& rotation, const Vec3& offset);
double mesh_volume(const TriMesh& mesh);  // signed; positive when oriented outwards
struct MassProperties {
  double volume;
  Vec3 centroid;
  Mat3 inertia;  // about the centroid, at unit density
};
MassProperties mass_properties(const TriMesh& mesh);  // exact, for a closed oriented mesh
std::string to_obj(const TriMesh& mesh);              // Wavefront OBJ text, as MuJoCo 2.2 reads it

// PNG textures, encoded in memory (OpenCV). Colours are RGB in [0, 1].
// An Archimedean spiral of two colours from the centre out (the cereal bowl: paper Sec. 6.3.1).
std::string spiral_png(const Rgb& a, const Rgb& b, int turns, double phase, int size = 512);
// A printed carton: a background, bands and a block in the accent colour, moved by the seed.
std::string label_png(const Rgb& background, const Rgb& accent, std::uint64_t seed, int size = 256);

// Surface look of a material.
struct Look {
  double specular = 0.3;
  double shininess = 0.3;
  double reflectance = 0.0;
};
inline constexpr Look kMatte{0.1, 0.1, 0.0};
inline constexpr Look kPlastic{0.4, 0.5, 0.0};
inline constexpr Look kGlossy{0.8, 0.9, 0.05};  // glass, glazed ceramic, metal

// Contact properties shared by all geoms of an object.
struct Contact {
  double friction = 0.8;     // sliding
  double torsional = 0.005;  // m: resists spinning in a pinch (condim 4)
  double rolling = 0.0;      // m: > 0 switches on rolling friction (condim 6)
};

class ObjectBuilder {
 public:
  ObjectBuilder(std::string name, std::string description, const ObjectOptions& options);

  double scale() const { return scale_; }
  const ObjectOptions& options() const { return options_; }

  // A material named object_<name>. The primary material takes ObjectOptions::color. The seed
  // jitters hue and brightness of every material (saturation is kept: the features read it).
  std::string material(const std::string& name, const Rgb& rgb, const Look& look = kPlastic,
                       bool primary = false);
  // A material carrying a texture made from a PNG: object_<name>.png in the files.
  std::string textured_material(const std::string& name, const std::string& png,
                                const std::string& type, const Look& look,
                                const std::string& texrepeat = "1 1");
  // A builtin checker texture (the basket's weave).
  std::string checker_material(const std::string& name, const Rgb& a, const Rgb& b,
                               const Look& look, const std::string& texrepeat);
  Rgb jitter(const Rgb& rgb) const;  // the seed's variation of a colour

  // Geoms, in lengths at scale 1, in the body frame; the body is placed at the end.
  void box(const std::string& part, const Vec3& center, const Vec3& half,
           const std::string& material, const Mat3& rotation = kIdentity);
  void cylinder(const std::string& part, const Vec3& from, const Vec3& to, double radius,
                const std::string& material);
  void capsule(const std::string& part, const Vec3& from, const Vec3& to, double radius,
               const std::string& material);
  void sphere(const std::string& part, const Vec3& center, double radius,
              const std::string& material);
  // A generated convex (or, for rendering, concave: collisions use its hull) mesh.
  void mesh(const std::string& part, TriMesh mesh, const std::string& material);

  void graspable(const std::string& part);
  void note(const std::string& text);

  // Lays out the body: one density for all parts so that the total is `mass` (kg at scale 1),
  // bounding box centred on x = y = 0 with its bottom on z = 0.
  ObjectSpec finish(double mass, std::array<double, 2> plausible_mass, Contact contact,
                    bool rolls = false);

 private:
  // MuJoCo 2.2 weighs a mesh geom by the box of equal inertia, not by its volume (a cup's
  // box is the full cylinder), so the body's mass and inertia are computed here, exactly, and
  // given to MuJoCo as the body's <inertial>.
  struct Geom {
    std::string part;
    std::string attributes;  // type, size, pos, material: everything but the contact
    double volume;
    Vec3 centroid;  // body frame
    Mat3 inertia;   // about the centroid, body axes, at unit density
    Vec3 lo, hi;    // bounding box in the body frame
  };
  void add(Geom geom);
  std::string png_texture(const std::string& name, const std::string& png, const std::string& type);

  std::string name_, description_;
  ObjectOptions options_;
  double scale_;
  MjcfParts parts_;
  std::vector<Geom> geoms_;
  std::vector<std::string> graspable_, notes_;
  int material_count_ = 0;
};

// The recipes, by family (objects_tableware.cpp, objects_everyday.cpp).
ObjectSpec make_martini_glass(const ObjectOptions& o);
ObjectSpec make_mug(const ObjectOptions& o);
ObjectSpec make_tea_cup(const ObjectOptions& o);
ObjectSpec make_cereal_bowl(const ObjectOptions& o);
ObjectSpec make_plain_bowl(const ObjectOptions& o);
ObjectSpec make_plastic_cup(const ObjectOptions& o);
ObjectSpec make_can(const ObjectOptions& o);
ObjectSpec make_salt_shaker(const ObjectOptions& o);
ObjectSpec make_thick_pencil(const ObjectOptions& o);
ObjectSpec make_stapler(const ObjectOptions& o);
ObjectSpec make_eraser(const ObjectOptions& o);
ObjectSpec make_box(const ObjectOptions& o);
ObjectSpec make_tea_box(const ObjectOptions& o);
ObjectSpec make_tea_box_2(const ObjectOptions& o);
ObjectSpec make_pencil_box(const ObjectOptions& o);
ObjectSpec make_ball(const ObjectOptions& o);
ObjectSpec make_bat(const ObjectOptions& o);
ObjectSpec make_basket(const ObjectOptions& o);

// Formats numbers for MJCF attributes (shortest round-trip form).
std::string num(double x);
std::string vec(const Vec3& v);

}  // namespace smoothbeta::sim::internal
