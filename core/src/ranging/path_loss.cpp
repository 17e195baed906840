#include "indoorfuse/ranging/path_loss.hpp"

#include <cmath>

namespace indoorfuse::ranging {

Status PathLossModel::validate() const {
  if (!is_finite(rssi_at_1m_dbm) || !is_finite(exponent) || !is_finite(shadowing_sigma_db)) {
    return Status::kNonFiniteInput;
  }
  if (!(exponent > Real(0)) || shadowing_sigma_db < Real(0)) return Status::kInvalidConfig;
  return Status::kOk;
}

Real PathLossModel::rssi_at_dbm(Real distance_m) const {
  return rssi_at_1m_dbm - Real(10) * exponent * std::log10(distance_m);
}

Real PathLossModel::range_m(Real rssi_dbm) const {
  return std::pow(Real(10), (rssi_at_1m_dbm - rssi_dbm) / (Real(10) * exponent));
}

Real PathLossModel::range_variance_m2(Real range_m) const {
  const Real sigma_m = range_m * kLn10 * shadowing_sigma_db / (Real(10) * exponent);
  return sigma_m * sigma_m;
}

}  // namespace indoorfuse::ranging
