// Earcons: short sounds that say what happened before any word does (start, stop, obstacle,
// fault, battery low, speed up, speed down, mute, button). They are made reproducibly by
// MakeEarcon() (tools/make_earcons writes sounds/*.wav with it), loaded with libsndfile, and
// played through the same sink as speech.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "nav_core/common/status.hpp"

namespace idog::access {

// The names of the shipped earcons, one file sounds/<name>.wav each.
const std::vector<std::string>& EarconNames();

// The samples of an earcon, 16-bit mono at `rate_hz`: tones with smooth edges (no clicks),
// the same every time.
std::vector<std::int16_t> MakeEarcon(const std::string& name, int rate_hz = 22050);

class EarconBank {
 public:
  static constexpr int kMaxEarconSeconds = 3;
  // Loads every <name>.wav of EarconNames() from `dir`; each must be mono at `rate_hz`.
  Status Load(const std::string& dir, int rate_hz = 22050);
  // Empty when unknown.
  const std::vector<std::int16_t>& Get(const std::string& name) const;
  std::size_t size() const { return sounds_.size(); }

 private:
  std::map<std::string, std::vector<std::int16_t>> sounds_;
};

}  // namespace idog::access
