#pragma once
// Resource limits: a run the machine cannot hold is refused before it starts (bad input, exit
// status 2, one message naming the key and the size the run would need) instead of growing
// until std::bad_alloc, the swap, or a full disk (docs/cases.md "Run size").
//
//   memory  the bytes a run keeps (each component's estimate of its arrays)
//           <= MemAvailable (Linux /proc/meminfo), and <= RLIMIT_AS when one is set
//   disk    the bytes an output file reaches <= the free space of its file system (statvfs)
//
// The estimates count the arrays a component allocates and nothing else (no allocator slack,
// no library overhead): they are lower bounds, so a refused run could not have completed and
// a run that fits is never refused.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace segmix::config {

struct Case;

/// Bytes of memory a new allocation can take now: MemAvailable, capped by RLIMIT_AS minus what
/// the process already maps; nullopt when neither can be read (no check then).
std::optional<double> available_memory_bytes();

/// Free bytes on the file system that holds `file` (its folder); nullopt when unknown.
std::optional<double> available_disk_bytes(const std::filesystem::path& file);

/// "3.2 GB", "512 B", "1.6e+14 B" for values beyond the units: for messages.
std::string format_bytes(double bytes);

/// Throw InputError(source, key, ...) when `bytes` exceeds available_memory_bytes(): "the run
/// would need 32 GB of memory for <what>; 20 GB are available". `bytes` may be inf.
void require_memory(const std::string& source, const std::string& key, double bytes,
                    std::string_view what);

/// The same for an output file of `bytes` on the file system of `file`.
void require_disk(const std::string& source, const std::string& key,
                  const std::filesystem::path& file, double bytes, std::string_view what);

/// Output times of a transient, t = 0 included: 1 + ceil(run.t_end / run.output_interval).
/// Throws InputError (key run.output_interval) when the count exceeds kMaxOutputTimes.
std::int64_t output_times(const Case& c);

/// Output times a transient may have: 2^53, the last count a double (the output time k dt)
/// still tells from the next; memory refuses far fewer (16 bytes each for t and yR).
inline constexpr double kMaxOutputTimes = 9007199254740992.0;

}  // namespace segmix::config
