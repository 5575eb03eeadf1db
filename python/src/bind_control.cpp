// control.hpp: controller parameters chosen from the model (Sec. 6.2, Eq. 14) and the
// control-error-aware grasping point (Sec. 6.3.2, Fig. 12).
#include "common.hpp"
#include "smoothbeta/control.hpp"

namespace smoothbeta::python {

namespace {

BorderRule parse_border(const std::string& name) {
  if (name == "constant") return BorderRule::kConstant;
  if (name == "renormalise" || name == "renormalize") return BorderRule::kRenormalise;
  throw std::invalid_argument("border must be 'constant' or 'renormalise', not '" + name + "'");
}

}  // namespace

void bind_control(py::module_& m) {
  py::class_<ActionSpaceOptions>(
      m, "ActionSpace",
      "The free action parameters rho of Eq. 14 (model columns `columns`, bounds lower/upper) "
      "and the candidates searched: a grid of `steps` values per parameter, or `samples` "
      "seeded uniform draws.")
      .def(py::init([](std::vector<Index> columns, const ArrayLike& lower, const ArrayLike& upper,
                       Index steps, Index samples, std::uint64_t seed) {
             ActionSpaceOptions o;
             o.columns = std::move(columns);
             o.lower = vector_arg(lower, "lower");
             o.upper = vector_arg(upper, "upper");
             o.steps = steps;
             o.samples = samples;
             o.seed = seed;
             o.validate();
             return o;
           }),
           py::arg("columns"), py::arg("lower"), py::arg("upper"), py::kw_only(),
           py::arg("steps") = ActionSpaceOptions{}.steps,
           py::arg("samples") = ActionSpaceOptions{}.samples,
           py::arg("seed") = ActionSpaceOptions{}.seed)
      .def_readonly("columns", &ActionSpaceOptions::columns)
      .def_readonly("lower", &ActionSpaceOptions::lower)
      .def_readonly("upper", &ActionSpaceOptions::upper)
      .def_readonly("steps", &ActionSpaceOptions::steps)
      .def_readonly("samples", &ActionSpaceOptions::samples)
      .def_readonly("seed", &ActionSpaceOptions::seed)
      .def("candidates", &action_candidates, "The candidate actions, one per row.");

  py::class_<ActionChoice>(m, "ActionChoice", "Eq. 14's choice for one object.")
      .def_readonly("action", &ActionChoice::action)
      .def_readonly("index", &ActionChoice::index)
      .def_readonly("score", &ActionChoice::score)
      .def_readonly("alpha", &ActionChoice::alpha)
      .def_readonly("beta", &ActionChoice::beta)
      .def_readonly("candidates", &ActionChoice::candidates)
      .def_readonly("scores", &ActionChoice::scores)
      .def_readonly("posterior", &ActionChoice::posterior)
      .def("distribution", &ActionChoice::distribution)
      .def("mean", &ActionChoice::mean, "The predicted success of the chosen action.");

  py::class_<ActionChoices>(m, "ActionChoices", "Eq. 14's choices for n objects.")
      .def_readonly("candidates", &ActionChoices::candidates)
      .def_readonly("indices", &ActionChoices::indices)
      .def_readonly("actions", &ActionChoices::actions)
      .def_readonly("score", &ActionChoices::score)
      .def_readonly("alpha", &ActionChoices::alpha)
      .def_readonly("beta", &ActionChoices::beta)
      .def_readonly("scores", &ActionChoices::scores)
      .def_readonly("alphas", &ActionChoices::alphas)
      .def_readonly("betas", &ActionChoices::betas)
      .def("__len__", &ActionChoices::size)
      .def("at", &ActionChoices::at, py::arg("i"));

  m.def(
      "choose_action",
      [](const SmoothedBeta& model, const ArrayLike& object, const ActionSpaceOptions& space,
         const Criterion& criterion, std::uint64_t seed) {
        const VectorXd x = vector_arg(object, "object");
        if (criterion.kind() == CriterionKind::kCustom)
          return choose_action(model, x, space, criterion, seed);
        py::gil_scoped_release release;
        return choose_action(model, x, space, criterion, seed);
      },
      py::arg("model"), py::arg("object"), py::arg("space"),
      py::arg("criterion") = Criterion::mean(), py::arg("seed") = 0,
      "Eq. 14 for one object (its d - r features): the candidate action of largest criterion "
      "value ('mean' exploits; 'variance', 'ei', 'thompson', 'ucb' explore).");
  m.def(
      "choose_actions",
      [](const SmoothedBeta& model, const ArrayLike& objects, const ActionSpaceOptions& space,
         const Criterion& criterion, std::uint64_t seed) {
        const Rows x = rows_arg(objects, "objects");
        if (criterion.kind() == CriterionKind::kCustom)
          return choose_actions(model, x.view(), space, criterion, seed);
        return interruptible(
            [&] { return choose_actions(model, x.view(), space, criterion, seed); });
      },
      py::arg("model"), py::arg("objects"), py::arg("space"),
      py::arg("criterion") = Criterion::mean(), py::arg("seed") = 0,
      "The same for every row of `objects`; row i equals choose_action(..., object_seed(seed, "
      "i)).");
  m.def("object_seed", &object_seed, py::arg("seed"), py::arg("object"));

  py::class_<MapPoint>(m, "MapPoint", "A pixel of a map with its plain and blurred values.")
      .def_readonly("row", &MapPoint::row)
      .def_readonly("col", &MapPoint::col)
      .def_readonly("mean", &MapPoint::mean)
      .def_readonly("expected", &MapPoint::expected)
      .def("__repr__", [](const MapPoint& p) {
        return "MapPoint(row=" + std::to_string(p.row) + ", col=" + std::to_string(p.col) + ")";
      });
  py::class_<ControlErrorPoint>(m, "ControlErrorPoint",
                                "Fig. 12's two points: the map's argmax and the argmax of the "
                                "map averaged over the positioning error.")
      .def_readonly("plain", &ControlErrorPoint::plain)
      .def_readonly("robust", &ControlErrorPoint::robust)
      .def_readonly("blurred", &ControlErrorPoint::blurred)
      .def_readonly("radius", &ControlErrorPoint::radius);

  const auto options = [](double sigma, double truncation, const std::string& border,
                          double outside_value, std::uint64_t seed) {
    ControlErrorOptions o;
    o.sigma = sigma;
    o.truncation = truncation;
    o.border = parse_border(border);
    o.outside_value = outside_value;
    o.seed = seed;
    return o;
  };
  m.def(
      "blur_control_error",
      [options](const ArrayLike& map, double sigma, double truncation, const std::string& border,
                double outside_value) {
        const Rows rows = rows_arg(map, "mean_map");
        const ControlErrorOptions o = options(sigma, truncation, border, outside_value, 0);
        py::gil_scoped_release release;
        return blur_control_error(rows.view(), o);
      },
      py::arg("mean_map"), py::arg("sigma"), py::kw_only(),
      py::arg("truncation") = ControlErrorOptions{}.truncation, py::arg("border") = "constant",
      py::arg("outside_value") = ControlErrorOptions{}.outside_value,
      "The map (H x W) averaged over a Gaussian positioning error of `sigma` pixels, cut at "
      "truncation * sigma; landings outside the map count as outside_value ('constant') or are "
      "left out ('renormalise').");
  m.def(
      "control_error_aware_point",
      [options](const ArrayLike& map, double sigma, double truncation, const std::string& border,
                double outside_value, std::uint64_t seed) {
        const Rows rows = rows_arg(map, "mean_map");
        const ControlErrorOptions o = options(sigma, truncation, border, outside_value, seed);
        py::gil_scoped_release release;
        return control_error_aware_point(rows.view(), o);
      },
      py::arg("mean_map"), py::arg("sigma"), py::kw_only(),
      py::arg("truncation") = ControlErrorOptions{}.truncation, py::arg("border") = "constant",
      py::arg("outside_value") = ControlErrorOptions{}.outside_value,
      py::arg("seed") = ControlErrorOptions{}.seed,
      "Fig. 12: the plain argmax of a map of predicted success and the argmax of its blur.");

  py::class_<BestPoint>(m, "BestPoint", "The candidate best_point chose.")
      .def_readonly("candidate", &BestPoint::candidate, "Its index, row-major in the grid.")
      .def_readonly("score", &BestPoint::score, "The rule's score there.")
      .def_readonly("on_object", &BestPoint::on_object,
                    "Whether the object flags mark it as the object's.")
      .def("__repr__", [](const BestPoint& b) {
        return "BestPoint(candidate=" + std::to_string(b.candidate) +
               ", score=" + std::to_string(b.score) +
               ", on_object=" + (b.on_object ? "True" : "False") + ")";
      });
  m.def("best_rule_names", &best_rule_names, "The rules best_point takes, the default first.");
  m.def(
      "best_point",
      [options](const BetaPosterior& posterior, Index rows, Index cols, const py::object& object,
                const std::string& rule, double level, double sigma, std::uint64_t seed) {
        BestPointOptions o;
        try {
          o = parse_best_rule(rule);
        } catch (const std::invalid_argument& e) {
          throw py::value_error(std::string("rule: ") + e.what());
        }
        o.level = level;
        o.control = options(sigma, ControlErrorOptions{}.truncation, "constant",
                            ControlErrorOptions{}.outside_value, seed);
        std::vector<unsigned char> flags;
        if (!object.is_none()) {
          const auto array = py::array_t<unsigned char, py::array::c_style | py::array::forcecast>(
              py::array::ensure(object));
          if (!array) throw py::type_error("object: expected an array of 0/1 flags");
          flags.assign(array.data(), array.data() + array.size());
        }
        py::gil_scoped_release release;
        return best_point(posterior, rows, cols, flags, o);
      },
      py::arg("posterior"), py::arg("rows"), py::arg("cols"), py::arg("object") = py::none(),
      py::kw_only(), py::arg("rule") = best_rule_name(BestPointOptions{}),
      py::arg("level") = BestPointOptions{}.level, py::arg("sigma") = 0.0,
      py::arg("seed") = ControlErrorOptions{}.seed,
      "The point to send the hand to over a rows x cols grid (row-major) of posteriors, as "
      "`smoothbeta predict --image --best RULE` chooses it: rule 'mean' (the paper's argmax of "
      "the mean), 'lower' (the lower end of the credible interval of mass `level`), 'robust' or "
      "'robust-lower' (those blurred by a positioning error of `sigma` grid cells), each "
      "optionally '+object': only among the candidates whose `object` flag is nonzero (one per "
      "candidate, e.g. vision.segment_object's mask at the candidates' pixels), when any is. "
      "Ties are broken by `seed`. ValueError for an unknown rule or mismatched sizes.");
}

}  // namespace smoothbeta::python
