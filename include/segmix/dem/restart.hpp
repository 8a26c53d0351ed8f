#pragma once
// What a restart may change (docs/dem.md section 5, docs/output-safety.md). `segmix dem
// --restart CK --set K=V` continues the particles, walls and measurements saved in CK: a key
// that defines them (dem.seed, initial.*, flow.*, mixture.*, the contact law, the bins, ...)
// cannot take another value, or the output would record values the particles never had. Only
// the keys of restart_keys() may differ from the checkpoint's case; run.t_end may not be
// shorter than the time already sheared (checked by the run driver, which knows that time).

#include <span>
#include <string>
#include <string_view>

namespace segmix::dem {

/// A key a restart may change, and why that is safe.
struct RestartKey {
  std::string_view name;
  std::string_view why;
};
/// The keys a restart may change, in the order the docs list them.
std::span<const RestartKey> restart_keys();

/// Compare the resolved case of a checkpoint (`saved`, TOML) with the case of the run that
/// continues it (`now`, the same plus the restart's --set): throws config::InputError (source
/// `option`, e.g. "--restart") naming the first other key that differs, with both values.
void check_restart_case(const std::string& saved, const std::string& now,
                        const std::string& option);

}  // namespace segmix::dem
