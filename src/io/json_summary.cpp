#include "segmix/io/json_summary.hpp"

#include <cmath>

#include "segmix/config/calibration_envelope.hpp"
#include "segmix/io/schema.hpp"

namespace segmix::io {

nlohmann::json calibration_json(const config::CalibrationEnvelope& e) {
  nlohmann::json outside = nlohmann::json::array();
  for (const auto& x : e.outside) outside.push_back(std::string(x.quantity));
  return {{"runs", e.runs ? nlohmann::json(*e.runs) : nlohmann::json(nullptr)},
          {"within", e.within()},
          {"outside", outside},
          {"held_out_yR_f_error", e.held_out_yR_f_error ? nlohmann::json(*e.held_out_yR_f_error)
                                                        : nlohmann::json(nullptr)}};
}

nlohmann::json case_summary(const config::Case& c) {
  nlohmann::json j;
  j["source"] = c.source;
  j["mixture"] = std::string(config::to_string(c.mixture.kind));
  j["cells"] = c.numerics.cells;
  j["mean_c"] = c.initial.c0;
  j["pressure"] = std::string(config::to_string(c.model.pressure));
  j["overburden"] = c.overburden();
  j["overburden_lithostatic"] = c.overburden() / c.lithostatic();
  j["p_crit"] = c.p_crit() ? nlohmann::json(*c.p_crit()) : nlohmann::json(nullptr);
  j["rho_B"] = c.rho_B();
  j["lithostatic"] = c.lithostatic();
  j["D"] = c.diffusivity();
  j["case"] = nlohmann::json::parse(c.resolved_json);
  j["software"] = provenance_json();
  if (const auto e = config::calibration_envelope(c)) j["calibration"] = calibration_json(*e);
  return j;
}

std::optional<std::string> first_non_finite(const nlohmann::json& j) {
  if (j.is_number_float()) {
    if (std::isfinite(j.get<double>())) return std::nullopt;
    return std::string();
  }
  // (a key's '~' and '/' escaped as a JSON pointer has them, RFC 6901)
  auto below = [](const std::string& key, const std::optional<std::string>& rest) {
    if (!rest) return std::optional<std::string>();
    std::string token;
    for (const char ch : key) token += ch == '~' ? "~0" : ch == '/' ? "~1" : std::string(1, ch);
    return std::optional<std::string>("/" + token + *rest);
  };
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      if (auto at = below(it.key(), first_non_finite(it.value()))) return at;
  } else if (j.is_array()) {
    for (std::size_t k = 0; k < j.size(); ++k)
      if (auto at = below(std::to_string(k), first_non_finite(j[k]))) return at;
  }
  return std::nullopt;
}

}  // namespace segmix::io
