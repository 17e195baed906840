// Accuracy protocols of the public datasets (private to the host library; run_accuracy() in
// accuracy_run.cpp calls them by folder). What each measures: docs/accuracy-notes.md.
#pragma once

#include <string>
#include <vector>

#include "accuracy/accuracy.hpp"

namespace indoorfuse::host::detail {

void navigine_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);
void oxford_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);
void ng_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);
void mpu_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);
void xio_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);
void ilc_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);
void uji_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);
/// accuracy_ipin.cpp.
void ipin_protocol(const std::string& dir, std::vector<AccuracyRow>* rows);

}  // namespace indoorfuse::host::detail
