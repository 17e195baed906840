#include "indoorfuse/host/eval/beacon_fits.hpp"

namespace indoorfuse::host {

BeaconFits fit_beacons(const std::vector<BeaconSample>& samples, std::size_t beacons, const BeaconFitRule& rule) {
  std::vector<std::vector<ranging::RssiDistanceSample>> per(beacons);
  std::vector<ranging::RssiDistanceSample> pooled;
  pooled.reserve(samples.size());
  for (const BeaconSample& s : samples) {
    if (s.beacon >= beacons) continue;
    per[s.beacon].push_back(s.sample);
    pooled.push_back(s.sample);
  }
  BeaconFits out;
  out.pooled_ok = ranging::fit_joint(Span<const ranging::RssiDistanceSample>(pooled.data(), pooled.size()),
                                     &out.pooled) == Status::kOk;
  if (!out.pooled_ok) out.pooled.model = rule.fallback;
  out.models.resize(beacons);
  out.own.resize(beacons);
  for (std::size_t b = 0; b < beacons; ++b) {
    ranging::PathLossFit f;
    const bool own = per[b].size() >= rule.min_samples &&
                     ranging::fit_joint(Span<const ranging::RssiDistanceSample>(per[b].data(), per[b].size()), &f) ==
                         Status::kOk &&
                     f.model.exponent > rule.min_exponent && f.model.exponent < rule.max_exponent &&
                     f.model.shadowing_sigma_db > 0;
    out.own[b] = own;
    out.models[b] = own ? f.model : out.pooled.model;
  }
  return out;
}

}  // namespace indoorfuse::host
