// Stand-in when the build did not find MRPT: the comparison is reported as absent.
#include "indoorfuse/host/eval/speed_bench.hpp"

namespace indoorfuse::host {

bool have_mrpt() { return false; }

std::optional<double> mrpt_ns_per_particle(std::size_t, std::size_t, int) { return std::nullopt; }

std::optional<double> mrpt_same_numerics_ns_per_particle(std::size_t, std::size_t, int) { return std::nullopt; }

}  // namespace indoorfuse::host
