#pragma once
/// A finished load case as JSON, without loss: what `wovenform meso` keeps in its output
/// directory so that a rerun reuses the case instead of computing it again
/// (pipelines/meso_case_store.hpp). Every double is written as its hexadecimal form (printf
/// "%a": exact, and "inf", "nan" survive, which JSON numbers do not), so the tables assembled
/// from a reused case are those of the run that computed it, bit for bit.
/// LoadCaseResult::to_json is the other, readable and rounded, form for summary.json.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "meso/virtual_tests/virtual_tests.hpp"

namespace wovenform::meso {

/// Every member of the result.
nlohmann::json load_case_record(const LoadCaseResult& r);

/// Inverse of load_case_record; InputError(file, pointer, value, expected) on a missing or
/// malformed member (a record is read back from disk: it may have been edited or damaged).
LoadCaseResult load_case_from_record(const nlohmann::json& j, const std::string& file);

/// "%a" of x, and its inverse (InputError naming file and pointer when not a number's text).
std::string exact_double_text(double x);
double exact_double_from_text(const nlohmann::json& v, const std::string& file,
                              const std::string& pointer);
/// The same for a vector: a JSON array of "%a" texts, and back (InputError naming file and the
/// element's pointer).
nlohmann::json exact_doubles_text(const std::vector<double>& v);
std::vector<double> exact_doubles_from_text(const nlohmann::json& a, const std::string& file,
                                            const std::string& pointer);

}  // namespace wovenform::meso
