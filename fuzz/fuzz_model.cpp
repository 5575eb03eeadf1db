// The model file's payload parser. A mutated file almost never passes the CRC-32 check, so the
// input here is a payload: the harness frames it (magic, version, length, checksum) the way
// model_file.hpp documents, computing the checksum itself, so that every input reaches the
// parser. Both format versions are tried. A model that loads must then answer a query.
#include <boost/crc.hpp>
#include <string>

#include "fuzz_util.hpp"
#include "smoothbeta/model_file.hpp"

namespace {

void append_le(std::string& out, std::uint64_t value, int bytes) {
  for (int b = 0; b < bytes; ++b) out.push_back(static_cast<char>((value >> (8 * b)) & 0xFF));
}

std::string framed(const std::uint8_t* payload, std::size_t size, std::uint32_t version) {
  std::string file = "SMBETA\r\n";
  append_le(file, version, 4);
  append_le(file, size, 8);
  file.append(reinterpret_cast<const char*>(payload), size);
  boost::crc_32_type crc;
  crc.process_bytes(file.data() + 8, file.size() - 8);  // version, length and payload
  append_le(file, crc.checksum(), 4);
  return file;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace smoothbeta;
  static const bool limited = (fuzz::use_small_limits(), true);
  (void)limited;
  for (const std::uint32_t version : {std::uint32_t{1}, kModelFormatVersion}) {
    fuzz::expect_own_errors([&] {
      const LoadedModel loaded = deserialize_model(framed(data, size, version), "fuzz.sbm");
      const SmoothedDirichlet& engine = loaded.engine;
      // At the origin and at the first trial (when there is one): every parameter is finite
      // and at least the prior's there (the constant prior, or an adaptive prior's at that
      // point), which is what a loaded model must guarantee.
      RowMatrix queries = RowMatrix::Zero(engine.size() > 0 ? 2 : 1, engine.dims());
      if (engine.size() > 0) queries.row(1) = engine.trials().row(0);
      const RowMatrix posterior = engine.posterior(queries);
      const RowMatrix prior = engine.prior_at(queries);
      for (Index i = 0; i < posterior.rows(); ++i)
        for (Index c = 0; c < posterior.cols(); ++c)
          if (!std::isfinite(posterior(i, c)) || !(prior(i, c) > 0.0) ||
              posterior(i, c) < prior(i, c))
            __builtin_trap();
    });
  }
  return 0;
}
