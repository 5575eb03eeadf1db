// Objects from a user's MJCF file (load_object_file in objects.hpp): the body "object" and its
// assets are cut out of the file (objects_file_cut.cpp), compiled on a plane by MuJoCo, and
// moved to rest on z = 0 centred on x = y = 0.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "sim/mujoco_errors.hpp"
#include "sim/objects_build.hpp"
#include "sim/objects_xml.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta::sim {
namespace {

using internal::install_mujoco_handlers;

namespace fs = std::filesystem;

// A minimal world around the object, compiled from memory; returns null and sets `error`.
struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

ModelPtr compile_on_plane(const MjcfParts& parts, std::string& error) {
  // Compiled as the world compiles (world.cpp): radians, automatic limits.
  const std::string xml =
      "<mujoco model=\"object_check\">\n"
      "<compiler angle=\"radian\" autolimits=\"true\"/>\n<default>\n" +
      parts.defaults + "</default>\n<asset>\n" + parts.asset + "</asset>\n<worldbody>\n" +
      "<geom name=\"floor\" type=\"plane\" size=\"1 1 0.1\"/>\n" + parts.worldbody +
      "</worldbody>\n<contact>\n" + parts.contact + "</contact>\n<equality>\n" + parts.equality +
      "</equality>\n<sensor>\n" + parts.sensor + "</sensor>\n</mujoco>\n";
  // ~2 MB of name tables: not on the stack; freed with its files also when MuJoCo throws.
  struct VfsFree {
    void operator()(mjVFS* v) const {
      mj_deleteVFS(v);
      delete v;
    }
  };
  install_mujoco_handlers();
  std::unique_ptr<mjVFS, VfsFree> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  auto add = [&](const std::string& name, const std::string& bytes) {
    if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(bytes.size())) != 0)
      return false;
    std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name.c_str())], bytes.data(), bytes.size());
    return true;
  };
  ModelPtr model;
  if (!add("object_check.xml", xml)) {
    error = "cannot build the virtual file system";
  } else {
    bool ok = true;
    for (const auto& f : parts.files)
      if (!add(f.name, f.bytes)) {
        error = "cannot add " + f.name + " to the virtual file system (repeated name?)";
        ok = false;
      }
    char message[1000] = "";
    if (ok) model.reset(mj_loadXML("object_check.xml", vfs.get(), message, sizeof message));
    if (ok && !model) error = message;
  }
  return model;
}

struct Placement {
  double lo[3], hi[3];
  double mass = 0.0, friction = 0.0;
  double body_pos[3];
};

// Bounding box (world frame, at the reference pose) and mass of the body "object"'s subtree.
Placement measure(const mjModel* m, const std::string& path) {
  const int root = mj_name2id(m, mjOBJ_BODY, "object");
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  mj_forward(m, d.get());
  Placement p;
  for (int k = 0; k < 3; ++k) {
    p.lo[k] = std::numeric_limits<double>::infinity();
    p.hi[k] = -p.lo[k];
    p.body_pos[k] = d->xpos[3 * root + k];
  }
  auto in_subtree = [&](int body) {
    for (; body > 0; body = m->body_parentid[body])
      if (body == root) return true;
    return false;
  };
  for (int b = 0; b < m->nbody; ++b)
    if (in_subtree(b)) p.mass += m->body_mass[b];
  bool any = false;
  for (int g = 0; g < m->ngeom; ++g) {
    if (!in_subtree(m->geom_bodyid[g])) continue;
    const double* x = d->geom_xpos + 3 * g;
    const double* r = d->geom_xmat + 9 * g;  // row-major: column j is the geom's axis j
    const double* s = m->geom_size + 3 * g;
    if (!any) p.friction = m->geom_friction[3 * g];
    any = true;
    auto extend = [&](const double local[3]) {
      for (int k = 0; k < 3; ++k) {
        const double w =
            x[k] + r[3 * k] * local[0] + r[3 * k + 1] * local[1] + r[3 * k + 2] * local[2];
        p.lo[k] = std::min(p.lo[k], w);
        p.hi[k] = std::max(p.hi[k], w);
      }
    };
    switch (m->geom_type[g]) {
      case mjGEOM_PLANE:
        throw FileError(path, "the body \"object\" holds a plane geom: an object must be finite");
      case mjGEOM_MESH: {
        const int id = m->geom_dataid[g];
        for (int v = 0; v < m->mesh_vertnum[id]; ++v) {
          const float* f = m->mesh_vert + 3 * (m->mesh_vertadr[id] + v);
          const double local[3] = {f[0], f[1], f[2]};
          extend(local);
        }
        break;
      }
      case mjGEOM_BOX:
      case mjGEOM_ELLIPSOID:  // its box is a bound; exact enough to place it
        for (int c = 0; c < 8; ++c) {
          const double local[3] = {c & 1 ? s[0] : -s[0], c & 2 ? s[1] : -s[1],
                                   c & 4 ? s[2] : -s[2]};
          extend(local);
        }
        break;
      case mjGEOM_SPHERE:
      case mjGEOM_CAPSULE:
      case mjGEOM_CYLINDER: {
        const double radius = s[0];
        const double half = m->geom_type[g] == mjGEOM_SPHERE ? 0.0 : s[1];
        for (int end = -1; end <= 1; end += 2)
          for (int k = 0; k < 3; ++k) {
            // An end disc of radius r reaches r*sqrt(1-a_k^2) along axis k, a sphere (the
            // capsule's ends) r.
            const double axis_k = r[3 * k + 2];
            const double reach = m->geom_type[g] == mjGEOM_CYLINDER
                                     ? radius * std::sqrt(std::max(0.0, 1 - axis_k * axis_k))
                                     : radius;
            const double centre = x[k] + end * half * axis_k;
            p.lo[k] = std::min(p.lo[k], centre - reach);
            p.hi[k] = std::max(p.hi[k], centre + reach);
          }
        break;
      }
      default: {  // height fields: the bounding sphere
        for (int k = 0; k < 3; ++k) {
          p.lo[k] = std::min(p.lo[k], x[k] - m->geom_rbound[g]);
          p.hi[k] = std::max(p.hi[k], x[k] + m->geom_rbound[g]);
        }
      }
    }
  }
  if (!any) throw FileError(path, "the body \"object\" has no geoms");
  if (!(p.mass > 0)) throw FileError(path, "the body \"object\" has no mass");
  return p;
}

using internal::Quat;
using internal::multiply;

// Rotation of about `degrees` about the world axis `axis` (0, 1, 2).
Quat axis_quat(int axis, double degrees) {
  const double half = 0.5 * degrees * 3.14159265358979323846 / 180.0;
  Quat q{std::cos(half), 0, 0, 0};
  q[1 + axis] = std::sin(half);
  return q;
}

internal::Vec3 rotate(const Quat& q, const internal::Vec3& v) {
  const Quat p = multiply(multiply(q, {0, v[0], v[1], v[2]}), {q[0], -q[1], -q[2], -q[3]});
  return {p[1], p[2], p[3]};
}

template <std::size_t N>
std::array<double, N> parse_numbers(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  std::array<double, N> out{};
  for (auto& x : out)
    if (!(in >> x)) throw std::invalid_argument("posed: cannot read " + what + " \"" + text + "\"");
  return out;
}

}  // namespace

void ObjectPose::validate() const {
  for (auto [value, name] : {std::pair{roll, "roll"}, {pitch, "pitch"}, {yaw, "yaw"}})
    if (!(std::isfinite(value) && std::abs(value) <= 360.0))
      throw std::invalid_argument(std::string("ObjectPose::") + name +
                                  " must be finite, in [-360, 360] degrees, got " +
                                  internal::num(value));
}

ObjectSpec posed(const ObjectSpec& object, const ObjectPose& pose) {
  pose.validate();
  if (pose.identity()) return object;
  // The opening tag of the root body: <body name="object" ...>.
  const std::string& body = object.parts.worldbody;
  std::size_t begin = 0, end = std::string::npos;
  for (std::size_t at = body.find("<body"); at != std::string::npos;
       at = body.find("<body", at + 1)) {
    const std::size_t close = body.find('>', at);
    if (close == std::string::npos) break;
    if (body.substr(at, close - at).find("name=\"object\"") != std::string::npos) {
      begin = at, end = close;
      break;
    }
  }
  if (end == std::string::npos)
    throw std::invalid_argument("posed: object '" + object.name + "' has no body \"object\"");
  std::string tag = body.substr(begin, end - begin);
  const bool self_closing = !tag.empty() && tag.back() == '/';
  if (self_closing) tag.pop_back();
  internal::Vec3 pos{0, 0, 0};
  Quat quat{1, 0, 0, 0};
  std::string kept;
  static const std::regex attribute(R"re(\s+([A-Za-z_]+)="([^"]*)")re");
  for (auto it = std::sregex_iterator(tag.begin(), tag.end(), attribute);
       it != std::sregex_iterator(); ++it) {
    const std::string key = (*it)[1], value = (*it)[2];
    if (key == "pos") {
      pos = parse_numbers<3>(value, "pos");
    } else if (key == "quat") {
      quat = parse_numbers<4>(value, "quat");
    } else if (key == "euler" || key == "axisangle" || key == "xyaxes" || key == "zaxis") {
      throw std::invalid_argument("posed: the body \"object\" of '" + object.name +
                                  "' is oriented by " + key + "; only quat can be composed");
    } else {
      kept += ' ' + key + "=\"" + value + '"';
    }
  }
  // Roll first, then pitch, then yaw, all about world axes: q = qz qy qx q_old.
  const Quat turn =
      multiply(axis_quat(2, pose.yaw), multiply(axis_quat(1, pose.pitch), axis_quat(0, pose.roll)));
  const Quat q = multiply(turn, quat);
  pos = rotate(turn, pos);
  const auto with = [&](const internal::Vec3& p) {
    ObjectSpec out = object;
    out.parts.worldbody = body.substr(0, begin) + "<body" + kept + " pos=\"" + internal::vec(p) +
                          "\" quat=\"" + internal::num(q[0]) + ' ' + internal::num(q[1]) + ' ' +
                          internal::num(q[2]) + ' ' + internal::num(q[3]) + '"' +
                          (self_closing ? "/" : "") + body.substr(end);
    return out;
  };
  ObjectSpec out = with(pos);
  std::string error;
  ModelPtr model = compile_on_plane(out.parts, error);
  if (!model) throw std::invalid_argument("posed: cannot compile '" + object.name + "': " + error);
  const Placement p = measure(model.get(), object.name);
  out =
      with({pos[0] - (p.lo[0] + p.hi[0]) / 2, pos[1] - (p.lo[1] + p.hi[1]) / 2, pos[2] - p.lo[2]});
  out.size = {p.hi[0] - p.lo[0], p.hi[1] - p.lo[1], p.hi[2] - p.lo[2]};
  out.notes.push_back("posed: roll " + internal::num(pose.roll) + ", pitch " +
                      internal::num(pose.pitch) + ", yaw " + internal::num(pose.yaw) + " degrees");
  return out;
}

ObjectSpec load_object_file(const std::string& path) {
  internal::CutObject cut = internal::cut_object(path);

  cut.parts.worldbody = cut.body_with_pos(cut.pos);
  std::string error;
  ModelPtr model = compile_on_plane(cut.parts, error);
  if (!model) throw FileError(path, "MuJoCo cannot compile the object: " + error);
  const Placement before = measure(model.get(), path);
  // Rest on z = 0, centred on x = y = 0: move the body by the offset of its bounding box.
  const internal::Vec3 pos{before.body_pos[0] - (before.lo[0] + before.hi[0]) / 2,
                           before.body_pos[1] - (before.lo[1] + before.hi[1]) / 2,
                           before.body_pos[2] - before.lo[2]};
  cut.parts.worldbody = cut.body_with_pos(internal::vec(pos));
  model = compile_on_plane(cut.parts, error);
  if (!model) throw FileError(path, "MuJoCo cannot compile the placed object: " + error);
  const Placement after = measure(model.get(), path);

  ObjectSpec spec;
  spec.name = fs::path(path).stem().string();
  spec.description = cut.description;
  spec.parts = cut.parts;
  spec.mass = after.mass;
  spec.plausible_mass = {after.mass, after.mass};  // only the file knows: its own mass
  spec.size = {after.hi[0] - after.lo[0], after.hi[1] - after.lo[1], after.hi[2] - after.lo[2]};
  spec.friction = after.friction;
  spec.geoms = cut.geoms;
  spec.notes = cut.notes;
  spec.notes.push_back("graspable parts unknown: not declared by the file");
  spec.source = path;
  return spec;
}

}  // namespace smoothbeta::sim
