// Accuracy protocols of the public datasets, one file per dataset (the registry in
// accuracy_run.cpp calls them by folder). What each measures: docs/accuracy-notes.md.
#pragma once

#include <string>
#include <vector>

#include "accuracy/accuracy.hpp"

namespace indoorfuse::host::detail {

/// The config the protocols run as `best`: the preset, or run_accuracy's `best` while it runs.
fusion::LocalizerConfig best_preset();

void navigine_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);  // steps_protocols.cpp
void oxford_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);    // steps_protocols.cpp
void ng_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);        // ng_protocol.cpp
void mpu_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);       // imu_protocols.cpp
void xio_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);       // imu_protocols.cpp
void ilc_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);       // ilc_protocol.cpp
void uji_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);       // uji_protocol.cpp
// ipin_protocol.cpp
void ipin_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);

}  // namespace indoorfuse::host::detail
