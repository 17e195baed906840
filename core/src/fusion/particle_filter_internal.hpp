// Constants the particle filter's two files share (particle_filter.cpp: configuration,
// spreading and prediction; particle_filter_update.cpp: likelihoods, recovery, resampling and
// the estimate).
#pragma once

#include "indoorfuse/base/real.hpp"

namespace indoorfuse::fusion::detail {

constexpr Real kImpossible = Real(-1e30);  // log-weight of a particle outside the site
/// 10 log10(d) = (5 / log2 10) log2(d^2).
constexpr Real kTenLog10PerLog2Sq = Real(5.0 / 3.32192809488736234787);

}  // namespace indoorfuse::fusion::detail
