// Cutting an object out of a user's MJCF file (objects_xml.hpp: cut_object). MuJoCo checks
// everything it compiles; what is checked here is what MuJoCo would accept but the world would
// not: the conventions of mjcf.hpp, and file references that must be carried in memory.
#include <algorithm>
#include <array>
#include <boost/math/constants/constants.hpp>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/objects_build.hpp"
#include "sim/objects_xml.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta::sim::internal {
namespace {

namespace fs = std::filesystem;

struct Edit {  // replace [begin, end) of the source by text (begin == end: an insertion)
  std::size_t begin, end;
  std::string text;
};

std::string apply_edits(const std::string& text, std::size_t begin, std::size_t end,
                        std::vector<Edit> edits) {
  // From the back, so that earlier offsets stay valid.
  std::stable_sort(edits.begin(), edits.end(),
                   [](const Edit& a, const Edit& b) { return a.begin > b.begin; });
  std::string out = text.substr(begin, end - begin);
  for (const auto& e : edits)
    if (e.begin >= begin && e.end <= end) out.replace(e.begin - begin, e.end - e.begin, e.text);
  return out;
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

constexpr double kPi = boost::math::double_constants::pi;

std::string quat_text(const Quat& q) {
  return num(q[0]) + ' ' + num(q[1]) + ' ' + num(q[2]) + ' ' + num(q[3]);
}

class Cutter {
 public:
  Cutter(const std::string& path, std::string text) : path_(path), text_(std::move(text)) {}

  CutObject run() {
    try {
      elements_ = parse_xml(text_);
    } catch (const std::runtime_error& e) {
      throw FileError(path_, std::string("not a valid XML document: ") + e.what());
    }
    const XmlElement& root = elements_[0];
    if (root.tag != "mujoco")
      fail(root, "the root element is <" + root.tag + ">; an MJCF file starts with <mujoco>");
    for (int c : root.children) read_compiler(elements_[c]);
    CutObject out;
    const XmlAttribute* model = root.attribute("model");
    out.description = "from " + path_ + (model ? " (model \"" + model->value + "\")" : "");
    int body = -1;
    std::string defaults;
    for (int c : root.children) {
      const XmlElement& e = elements_[c];
      if (e.tag == "include") fail(e, "<include> is not supported: put the object in one file");
      if (e.tag == "asset") {
        for (int a : e.children) out.parts.asset += "    " + asset(elements_[a]) + "\n";
      } else if (e.tag == "worldbody") {
        body = find_body(e, out.notes);
      } else if (e.tag == "default") {
        std::vector<Edit> edits;
        angle_edits(e, edits);
        defaults += apply_edits(text_, e.content_begin, e.content_end, edits) + "\n";
      } else if (e.tag == "contact") {
        out.parts.contact += content(e);
      } else if (e.tag == "equality") {
        out.parts.equality += content(e);
      } else if (e.tag == "sensor") {
        out.parts.sensor += content(e);
      } else if (e.tag != "compiler") {
        out.notes.push_back("ignored <" + e.tag + "> (line " +
                            std::to_string(line_of(text_, e.begin)) + "): the world sets it");
      }
    }
    if (body < 0)
      throw FileError(path_, "no <worldbody> in the file: it must hold <body name=\"object\">");
    // The file's own defaults apply to its object only: as a class the object body opts into,
    // never to the table or the hand.
    const bool has_defaults = defaults.find('<') != std::string::npos;
    if (has_defaults)
      out.parts.defaults = "    <default class=\"object_main\">\n" + defaults + "    </default>\n";
    cut_body(elements_[body], has_defaults, out);
    out.parts.files = std::move(files_);
    return out;
  }

 private:
  [[noreturn]] void fail(const XmlElement& e, const std::string& what) const {
    throw FileError(path_, what, line_of(text_, e.begin));
  }
  std::string content(const XmlElement& e) const {
    return text_.substr(e.content_begin, e.content_end - e.content_begin) + "\n";
  }

  void read_compiler(const XmlElement& e) {
    if (e.tag != "compiler") return;
    for (const auto& a : e.attributes) {
      if (a.name == "meshdir") meshdir_ = a.value;
      if (a.name == "texturedir") texturedir_ = a.value;
      if (a.name == "assetdir") assetdir_ = a.value;
      if (a.name == "angle") degrees_ = a.value != "radian";
      if (a.name == "eulerseq") eulerseq_ = a.value;
    }
    if (eulerseq_.size() != 3) fail(e, "<compiler eulerseq> must have 3 letters");
  }

  std::vector<double> numbers(const XmlElement& e, const XmlAttribute& a, std::size_t count) const {
    std::istringstream in(a.value);
    std::vector<double> out;
    for (double x; in >> x;) out.push_back(x);
    if (out.size() != count || !in.eof())
      fail(e, a.name + "=\"" + a.value + "\": expected " + std::to_string(count) + " numbers");
    return out;
  }

  // The world's document is compiled with angle="radian" (world.cpp), whatever the file says:
  // orientations given as euler or axisangle become quaternions, hinge and ball joints' angles
  // become radians, so the object is the same in the world as in the user's file.
  void angle_edits(const XmlElement& scope, std::vector<Edit>& edits) const {
    const double unit = degrees_ ? kPi / 180 : 1.0;
    for (const auto& e : elements_) {
      if (e.begin < scope.begin || e.end > scope.end) continue;
      for (const auto& a : e.attributes) {
        Quat q{1, 0, 0, 0};
        if (a.name == "euler") {
          const auto angles = numbers(e, a, 3);
          for (int i = 0; i < 3; ++i) {
            // MuJoCo's rule: a lower-case axis rotates with the frame (post-multiplied), an
            // upper-case one is fixed (pre-multiplied).
            const char axis = eulerseq_[i];
            const int k = std::tolower(static_cast<unsigned char>(axis)) - 'x';
            if (k < 0 || k > 2) fail(e, "<compiler eulerseq> has a letter other than x, y, z");
            Quat r{std::cos(angles[i] * unit / 2), 0, 0, 0};
            r[1 + k] = std::sin(angles[i] * unit / 2);
            q = std::islower(static_cast<unsigned char>(axis)) ? multiply(q, r) : multiply(r, q);
          }
        } else if (a.name == "axisangle") {
          const auto v = numbers(e, a, 4);
          const double norm = std::hypot(v[0], v[1], v[2]);
          if (norm == 0) fail(e, "axisangle with a zero axis");
          const double s = std::sin(v[3] * unit / 2) / norm;
          q = {std::cos(v[3] * unit / 2), v[0] * s, v[1] * s, v[2] * s};
        } else {
          continue;
        }
        edits.push_back({a.begin, a.value_end + 1, "quat=\"" + quat_text(q) + "\""});
      }
      const XmlAttribute* type = e.attribute("type");
      const bool angular =
          e.tag == "joint" && (!type || type->value == "hinge" || type->value == "ball");
      if (!angular || !degrees_) continue;
      for (const auto& a : e.attributes) {
        if (a.name != "range" && a.name != "ref" && a.name != "springref") continue;
        std::istringstream in(a.value);
        std::string converted;
        for (double x; in >> x;) converted += (converted.empty() ? "" : " ") + num(x * unit);
        edits.push_back({a.value_begin, a.value_end, converted});
      }
    }
  }

  // One asset element, its file references read into memory and renamed.
  std::string asset(const XmlElement& e) {
    const XmlAttribute* name = e.attribute("name");
    if (!name)
      fail(e, "<" + e.tag + "> in <asset> has no name: assets must be named object_<something>");
    if (!starts_with(name->value, "object_"))
      fail(e, "asset name \"" + name->value +
                  "\" must start with object_ (so that it cannot "
                  "clash with the world's or the hand's assets)");
    const XmlAttribute* type = e.attribute("type");
    if (e.tag == "texture" && type && type->value == "skybox")
      fail(e, "a skybox texture belongs to the world, not to an object");
    std::vector<Edit> edits;
    for (const auto& a : e.attributes) {
      if (!starts_with(a.name, "file")) continue;  // file, fileright, ..., fileback
      const bool mesh_like = e.tag == "mesh" || e.tag == "skin" || e.tag == "hfield";
      const std::string& dir = mesh_like ? meshdir_ : texturedir_;
      fs::path where =
          fs::path(a.value).is_absolute()
              ? fs::path(a.value)
              : fs::path(path_).parent_path() / (dir.empty() ? assetdir_ : dir) / a.value;
      const std::string element = "<" + e.tag + " name=\"" + name->value + "\"> refers to " +
                                  a.name + "=\"" + a.value + "\", which ";
      std::error_code ec;
      if (fs::is_directory(where, ec)) fail(e, element + "is a folder (" + where.string() + ")");
      std::ifstream in(where, std::ios::binary);
      if (!in) fail(e, element + "cannot be read (looked for " + where.string() + ")");
      std::ostringstream bytes;
      bytes << in.rdbuf();
      // MuJoCo cannot hold an empty file in memory, and no asset format is empty.
      if (bytes.str().empty()) fail(e, element + "is empty (" + where.string() + ")");
      const std::string renamed =
          "object_file" + std::to_string(files_.size()) + "_" + where.filename().string();
      files_.push_back({renamed, bytes.str()});
      edits.push_back({a.value_begin, a.value_end, renamed});
    }
    return apply_edits(text_, e.begin, e.end, edits);
  }

  int find_body(const XmlElement& worldbody, std::vector<std::string>& notes) const {
    int found = -1, others = 0;
    for (int c : worldbody.children) {
      const XmlAttribute* name = elements_[c].attribute("name");
      if (elements_[c].tag == "body" && name && name->value == "object")
        found = c;
      else
        ++others;
    }
    if (found < 0) {
      for (const auto& e : elements_) {
        const XmlAttribute* name = e.attribute("name");
        if (e.tag == "body" && name && name->value == "object")
          fail(e, "<body name=\"object\"> must be a direct child of <worldbody>, not nested");
      }
      fail(worldbody,
           "<worldbody> has no <body name=\"object\">: the object's root body must "
           "be named object");
    }
    if (others > 0)
      notes.push_back("ignored " + std::to_string(others) +
                      " other element(s) of <worldbody>: only the body \"object\" is taken");
    return found;
  }

  void cut_body(const XmlElement& body, bool has_defaults, CutObject& out) const {
    std::vector<Edit> edits;
    if (const XmlAttribute* pos = body.attribute("pos")) {  // replaced once it is measured
      edits.push_back({pos->begin, pos->value_end + 1, ""});
      out.pos = pos->value;
    }
    if (has_defaults && !body.attribute("childclass"))
      edits.push_back({body.name_end, body.name_end, " childclass=\"object_main\""});
    angle_edits(body, edits);
    bool free = false, other_joint = false;
    for (int c : body.children) {
      const XmlElement& j = elements_[c];
      const XmlAttribute* type = j.attribute("type");
      if (j.tag == "freejoint" || (j.tag == "joint" && type && type->value == "free"))
        free = true;
      else if (j.tag == "joint")
        other_joint = true;
    }
    if (!free && other_joint)
      fail(body,
           "the body \"object\" has joints but no free joint: it would be fixed to the "
           "table");
    if (!free) {
      if (body.content_begin == body.end) fail(body, "the body \"object\" is empty");
      edits.push_back(
          {body.content_begin, body.content_begin, "\n      <freejoint name=\"object_root\"/>"});
      out.notes.push_back("added a free joint to the body \"object\"");
    }
    // Every geom below the body, in document order.
    for (std::size_t i = 0; i < elements_.size(); ++i) {
      const XmlElement& g = elements_[i];
      if (g.tag != "geom" || g.begin < body.begin || g.end > body.end) continue;
      const XmlAttribute* name = g.attribute("name");
      if (!name) {
        const std::string given = "object_geom" + std::to_string(out.geoms.size());
        edits.push_back({g.name_end, g.name_end, " name=\"" + given + "\""});
        out.geoms.push_back(given);
      } else if (!starts_with(name->value, "object_")) {
        fail(g, "geom name \"" + name->value + "\" must start with object_ (object_<part>)");
      } else {
        out.geoms.push_back(name->value);
      }
    }
    if (out.geoms.empty()) fail(body, "the body \"object\" has no geoms");
    const std::string cut = apply_edits(text_, body.begin, body.end, edits);
    const std::size_t split = body.name_end - body.begin;  // just after "<body"
    out.body_before_pos = cut.substr(0, split);
    out.body_after_pos = cut.substr(split);
  }

  std::string path_, text_;
  std::vector<XmlElement> elements_;
  std::string meshdir_, texturedir_, assetdir_;
  bool degrees_ = true;  // MJCF's default
  std::string eulerseq_ = "xyz";
  std::vector<MjcfFile> files_;
};

}  // namespace

CutObject cut_object(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open the object file");
  std::ostringstream text;
  text << in.rdbuf();
  return Cutter(path, text.str()).run();
}

}  // namespace smoothbeta::sim::internal
