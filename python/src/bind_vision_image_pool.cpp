// vision/image_pool.hpp: an image as a pool of grasp candidates for one model (paper Sec. 5.2 and
// 6.3): every stride-th pixel described by the bank's responses, standardised as the model's
// trials were, one column per model feature (those of zero precision, which the kernel of
// Eq. 4-5 ignores, are not filtered and hold 0). The pool's features go straight into
// SmoothedBeta.posterior; PixelPool maps a candidate back to its pixel, and a vector of one
// value per candidate to a grasp map (grid).
#include <optional>

#include "vision_common.hpp"

namespace smoothbeta::python {

using vision::ImagePool;
using vision::ImagePoolOptions;
using vision::Pixel;
using vision::PixelPool;

namespace {

ImagePoolOptions pool_options(SMOOTHBETA_BANK_PARAMS) {
  ImagePoolOptions o;
  o.bank = bank_options(SMOOTHBETA_BANK_VALUES);
  o.validate();
  return o;
}

// None, a smoothbeta.Standardization or a FeatureScaler.
ImagePool make_pool(const SmoothedBeta& model, const py::object& standardization,
                    const ImagePoolOptions& options) {
  if (standardization.is_none()) return ImagePool(model, Standardization{}, options);
  if (py::isinstance<vision::FeatureScaler>(standardization))
    return ImagePool(model, standardization.cast<const vision::FeatureScaler&>(), options);
  return ImagePool(model, standardization.cast<const Standardization&>(), options);
}

// The features of the pool as a read-only numpy array sharing its memory (PoolHandle).
py::array features_view(const PoolHandle& h) {
  const RowMatrix& f = h.pool->features;
  auto* owner = new std::shared_ptr<PixelPool>(h.pool);
  py::capsule base(owner, [](void* p) { delete static_cast<std::shared_ptr<PixelPool>*>(p); });
  py::array a(py::dtype::of<double>(), {f.rows(), f.cols()},
              {static_cast<py::ssize_t>(f.cols() * sizeof(double)),
               static_cast<py::ssize_t>(sizeof(double))},
              f.data(), base);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

const char* const kPoolDoc =
    "The candidates of one image: grid_rows x grid_cols of them, row-major (candidate i is "
    "grid cell (i // grid_cols, i % grid_cols)), each one full-resolution pixel. `features` "
    "(size x model dims, float64, read-only) shares the pool's memory and stays valid after "
    "the pool is reused or dropped.";

}  // namespace

void bind_vision_image_pool(py::module_& v) {
  py::class_<Pixel>(v, "Pixel",
                    "A full-resolution pixel: row (y) and col (x), 0-based. Where a pixel is "
                    "taken, a (row, col) pair does too.")
      .def(py::init([](int row, int col) {
             return Pixel{row, col};
           }),
           py::arg("row") = 0, py::arg("col") = 0)
      .def_readwrite("row", &Pixel::row)
      .def_readwrite("col", &Pixel::col)
      .def("__eq__",
           [](const Pixel& a, const py::object& b) {
             try {
               return a == pixel_arg(b);
             } catch (const py::error_already_set&) {
               return false;
             } catch (const std::exception&) {
               return false;
             }
           })
      .def("__hash__", [](const Pixel& p) { return py::hash(py::make_tuple(p.row, p.col)); })
      .def("__iter__", [](const Pixel& p) { return py::iter(py::make_tuple(p.row, p.col)); })
      .def("__len__", [](const Pixel&) { return 2; })
      .def("__getitem__",
           [](const Pixel& p, int i) {
             if (i == 0 || i == -2) return p.row;
             if (i == 1 || i == -1) return p.col;
             throw py::index_error("a Pixel is (row, col)");
           })
      .def("__repr__",
           [](const Pixel& p) {
             return "Pixel(row=" + std::to_string(p.row) + ", col=" + std::to_string(p.col) + ")";
           })
      .def(py::pickle([](const Pixel& p) { return py::make_tuple(p.row, p.col); },
                      [](const py::tuple& t) { return pixel_arg(t); }));

  py::class_<ImagePoolOptions>(v, "ImagePoolOptions",
                               "An image pool's options: the bank's, without `features` (the "
                               "pool chooses them from the model).")
      .def(py::init([](SMOOTHBETA_BANK_PARAMS) { return pool_options(SMOOTHBETA_BANK_VALUES); }),
           py::kw_only(), SMOOTHBETA_BANK_ARGS, kBankArgsDoc)
      .def_readwrite("bank", &ImagePoolOptions::bank)
      .def("validate", &ImagePoolOptions::validate)
      .def("__repr__", [](const ImagePoolOptions& o) {
        return "<ImagePoolOptions: " + std::string(py::repr(py::cast(o.bank))) + ">";
      });

  py::class_<PoolHandle>(v, "PixelPool", kPoolDoc)
      .def(py::init<>(),
           "An empty pool: a workspace for ImagePool.compute(out=...) and "
           "ask_image(workspace=...).")
      .def_property_readonly("features", &features_view,
                             "size x model dims, standardised; inactive columns 0.")
      .def_property_readonly("grid_rows", [](const PoolHandle& h) { return h.pool->grid_rows; })
      .def_property_readonly("grid_cols", [](const PoolHandle& h) { return h.pool->grid_cols; })
      .def_property_readonly("stride", [](const PoolHandle& h) { return h.pool->stride; })
      .def_property_readonly(
          "roi", [](const PoolHandle& h) { return roi_value(h.pool->roi); },
          "The region sampled, (x, y, width, height) in image pixels.")
      .def_property_readonly("size", [](const PoolHandle& h) { return h.pool->size(); })
      .def("__len__", [](const PoolHandle& h) { return h.pool->size(); })
      .def_property_readonly("grid_size", [](const PoolHandle& h) { return h.pool->grid_size(); })
      .def(
          "pixel", [](const PoolHandle& h, Index i) { return h.pool->pixel(i); },
          py::arg("candidate"), "The pixel of candidate i (ValueError outside the grid).")
      .def(
          "candidate",
          [](const PoolHandle& h, const py::object& pixel) {
            return h.pool->candidate(pixel_arg(pixel));
          },
          py::arg("pixel"),
          "The candidate at a pixel, or -1 if it is not one of the grid's (outside the region, "
          "or between sampled rows or columns).")
      .def(
          "pixels",
          [](const PoolHandle& h) {
            const PixelPool& p = *h.pool;
            py::array_t<int> out({static_cast<py::ssize_t>(p.grid_size()), py::ssize_t{2}});
            auto o = out.mutable_unchecked<2>();
            for (Index i = 0; i < p.grid_size(); ++i) {
              const Pixel px = p.pixel(i);
              o(i, 0) = px.row;
              o(i, 1) = px.col;
            }
            return out;
          },
          "Every candidate's pixel: a grid_size x 2 int array of (row, col).")
      .def(
          "grid",
          [](const PoolHandle& h, const ArrayLike& values) {
            const PixelPool& p = *h.pool;
            const VectorXd x = vector_arg(values, "values");
            if (x.size() != p.grid_size())
              throw py::value_error("values has " + std::to_string(x.size()) +
                                    " entries; the pool has " + std::to_string(p.grid_size()) +
                                    " candidates");
            py::array_t<double> out({p.grid_rows, p.grid_cols});
            std::copy(x.data(), x.data() + x.size(), out.mutable_data());
            return out;
          },
          py::arg("values"),
          "One value per candidate (e.g. a posterior's mean) laid out as the grid_rows x "
          "grid_cols map over the region: a grasp map.")
      .def("__repr__", [](const PoolHandle& h) {
        return "<PixelPool: " + std::to_string(h.pool->grid_rows) + " x " +
               std::to_string(h.pool->grid_cols) + " candidates, " +
               std::to_string(h.pool->features.cols()) + " features>";
      });

  const std::string init_doc =
      std::string(
          "The pool of a model: standardization None (the model takes raw bank "
          "responses), a smoothbeta.Standardization (a mean and sd per model feature) "
          "or a FeatureScaler holding every model feature by name. Every model feature "
          "must be one of the bank's (ValueError naming those that are not). ") +
      kBankArgsDoc;
  py::class_<ImagePool>(
      v, "ImagePool",
      "An image as a pool of grasp candidates for one model (paper Sec. 5.2, 6.3): only the "
      "features of non-zero precision are filtered; each column equals the full bank's channel "
      "after FeatureScaler.apply, bit for bit.")
      .def(py::init([](const SmoothedBeta& model, const py::object& standardization,
                       SMOOTHBETA_BANK_PARAMS) {
             return make_pool(model, standardization, pool_options(SMOOTHBETA_BANK_VALUES));
           }),
           py::arg("model"), py::arg("standardization") = py::none(), py::kw_only(),
           SMOOTHBETA_BANK_ARGS, init_doc.c_str())
      .def(py::init([](std::vector<std::string> names, const ArrayLike& precision,
                       const py::object& standardization, SMOOTHBETA_BANK_PARAMS) {
             const ImagePoolOptions o = pool_options(SMOOTHBETA_BANK_VALUES);
             return ImagePool(std::move(names), vector_arg(precision, "precision"),
                              standardization.is_none()
                                  ? Standardization{}
                                  : standardization.cast<const Standardization&>(),
                              o);
           }),
           py::arg("feature_names"), py::arg("precision"), py::arg("standardization") = py::none(),
           py::kw_only(), SMOOTHBETA_BANK_ARGS,
           "The pool of a model given by its feature names (its columns, in order) and "
           "precisions; standardization None or a smoothbeta.Standardization.")
      .def(
          "compute",
          [](const ImagePool& pool, const ArrayLike& image, const py::object& out,
             const py::object& depth_value) {
            const Image img = image_arg(image);
            std::optional<Image> depth_image;
            if (!depth_value.is_none())
              depth_image = depth_arg(depth_value, "depth", img.mat().rows, img.mat().cols);
            const cv::Mat depth = depth_image ? depth_image->mat() : cv::Mat();
            if (out.is_none()) {
              PoolHandle fresh;
              interruptible([&] {
                pool.compute_with_depth(img.mat(), depth, *fresh.pool);
                return 0;
              });
              return py::cast(std::move(fresh));
            }
            PoolHandle& handle = out.cast<PoolHandle&>();
            handle.writable();
            // Held here too, so that the pool outlives the call whatever another thread does
            // with `out` meanwhile.
            const std::shared_ptr<PixelPool> target = handle.pool;
            try {
              interruptible([&] {
                pool.compute_with_depth(img.mat(), depth, *target);
                return 0;
              });
            } catch (...) {
              handle.empty_if(target);
              throw;
            }
            return out;
          },
          py::arg("image"), py::arg("out") = py::none(), py::arg("depth") = py::none(),
          "The PixelPool of one image (H x W x 3 uint8 BGR, or H x W float32 saturation). "
          "`depth`: the image's depth (H x W float32, NaN where missing; read_depth), which a "
          "model of height or object features needs (needs_depth; ValueError naming such a "
          "feature without it, or naming `depth` for another shape). "
          "`out`, a PixelPool, is filled and returned, its memory reused while no view of its "
          "features lives; a call that fails or is interrupted leaves it empty. Without the GIL; "
          "Ctrl-C stops it (KeyboardInterrupt). ValueError if the region does not fit in the "
          "image.")
      .def_property_readonly("feature_names", &ImagePool::feature_names)
      .def_property_readonly("active", &ImagePool::active,
                             "The model columns computed (non-zero precision), increasing.")
      .def_property_readonly("options", &ImagePool::options)
      .def_property_readonly("needs_depth", &ImagePool::needs_depth,
                             "Whether compute needs a depth image (an active feature is of the "
                             "height or object channel).")
      .def("__repr__", [](const ImagePool& p) {
        return "<ImagePool: " + std::to_string(p.active().size()) + " of " +
               std::to_string(p.feature_names().size()) + " features active, stride " +
               std::to_string(p.options().bank.stride) + ">";
      });
}

}  // namespace smoothbeta::python
