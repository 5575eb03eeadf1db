// The built-in object library: names, options, dispatch (recipes in objects_tableware.cpp and
// objects_everyday.cpp, the builder in objects_build.cpp, user files in objects_file.cpp).
#include "smoothbeta/sim/objects.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "sim/objects_build.hpp"

namespace smoothbeta::sim {
namespace {

using Recipe = ObjectSpec (*)(const ObjectOptions&);

// In the paper's order: the active-learning objects (Sec. 6.3.1), the training set (Fig. 9),
// the novel test objects (Table 3), then the rest of the list.
const std::vector<std::pair<std::string, Recipe>>& recipes() {
  using namespace internal;
  static const std::vector<std::pair<std::string, Recipe>> table{
      {"martini_glass", make_martini_glass},
      {"mug", make_mug},
      {"thick_pencil", make_thick_pencil},
      {"stapler", make_stapler},
      {"cereal_bowl", make_cereal_bowl},
      {"box", make_box},
      {"bat", make_bat},
      {"can", make_can},
      {"salt_shaker", make_salt_shaker},
      {"tea_box_2", make_tea_box_2},
      {"pencil_box", make_pencil_box},
      {"plastic_cup", make_plastic_cup},
      {"basket", make_basket},
      {"tea_box", make_tea_box},
      {"ball", make_ball},
      {"tea_cup", make_tea_cup},
      {"eraser", make_eraser},
      {"plain_bowl", make_plain_bowl},  // not in the paper: the cereal bowl's control
  };
  return table;
}

std::string joined_names() {
  std::string out;
  for (const auto& [name, recipe] : recipes()) out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace

void ObjectOptions::validate() const {
  if (color) {
    for (double c : *color)
      if (!(c >= 0.0 && c <= 1.0))
        throw std::invalid_argument("ObjectOptions::color: components must be in [0, 1], got " +
                                    internal::vec(*color));
  }
  if (!(scale >= 0.25 && scale <= 4.0))
    throw std::invalid_argument("ObjectOptions::scale must be in [0.25, 4], got " +
                                internal::num(scale));
  if (friction && !(*friction > 0.0 && *friction <= 5.0))
    throw std::invalid_argument("ObjectOptions::friction must be in (0, 5], got " +
                                internal::num(*friction));
}

std::vector<std::string> object_names() {
  std::vector<std::string> names;
  for (const auto& entry : recipes()) names.push_back(entry.first);
  return names;
}

ObjectSpec make_object(const std::string& name, const ObjectOptions& options) {
  options.validate();
  for (const auto& [known, recipe] : recipes())
    if (known == name) return recipe(options);
  throw std::invalid_argument("unknown object '" + name + "'; the objects are: " + joined_names());
}

}  // namespace smoothbeta::sim
