// A bounded, deterministic mutation fuzz of parseSampleBatch and loadSampleBatchJson: byte flips,
// truncations, insertions, deletions and duplications of valid binary and JSON batches each give
// a batch or an error with a message, never a crash (CI also runs it under ASan and UBSan); a
// batch that loads writes back to bytes that load to the same bytes again, and to JSON that loads
// to the same batch (but for the sign of zeros and NaN payloads).
#include "dextwin/sim/scene/sample_load.h"

#include <gtest/gtest.h>

#include <google/protobuf/stubs/logging.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dextwin::sim {
namespace {

// The default run; DEXTWIN_SAMPLE_FUZZ_SEED and DEXTWIN_SAMPLE_FUZZ_MUTANTS override them for
// longer runs by hand. The run also stops after kBudget (slow sanitizer builds).
constexpr std::uint32_t kSeed = 20240612;
constexpr int kMutants = 3000;  // per encoding
constexpr std::chrono::seconds kBudget{60};

long envOr(const char* name, long fallback) {
  const char* text = std::getenv(name);
  return text != nullptr && *text != '\0' ? std::strtol(text, nullptr, 10) : fallback;
}

// Uniform in [0, n): plain modulo of mt19937's output (fully specified, unlike the standard
// distributions), so the mutants are the same everywhere.
std::size_t below(std::mt19937& rng, std::size_t n) {
  return n == 0 ? 0 : static_cast<std::size_t>(rng() % n);
}

double number(std::mt19937& rng) {
  static constexpr std::array<double, 8> kSpecial = {0.0, -0.0, 1e-300, -1e300,
                                                     0.5, 1e6,  -3.25,  123456.789};
  if (below(rng, 4) == 0) return kSpecial[below(rng, kSpecial.size())];
  return (static_cast<double>(below(rng, 2000001)) - 1e6) / 1000.0;
}

// A valid batch of every feature, sized by the generator.
SampleBatch randomBatch(std::mt19937& rng) {
  SampleBatch b;
  b.producer_id =
      "producer-" + std::to_string(below(rng, 1000)) + (below(rng, 3) == 0 ? "\xc3\xa9" : "");
  b.sequence = (static_cast<std::uint64_t>(rng()) << 32) | rng();
  const std::size_t samples = below(rng, 12);
  for (std::size_t i = 0; i < samples; ++i) {
    TrajectorySample s;
    s.time_ns = static_cast<std::int64_t>(i) * 1'000'000 - static_cast<std::int64_t>(below(rng, 5));
    s.tool_id = static_cast<std::uint32_t>(below(rng, 8));
    s.position_mm = Vec3(number(rng), number(rng), number(rng));
    if (below(rng, 2) == 0) s.axis = Vec3(0.0, 0.6, 0.8);
    if (below(rng, 2) == 0) s.spindle_angle_rad = number(rng);
    b.trajectory.push_back(s);
  }
  const std::size_t series = below(rng, 3);
  for (std::size_t j = 0; j < series; ++j) {
    VibrationSeries v;
    v.sensor_id = static_cast<std::uint32_t>(below(rng, 4));
    v.axis = static_cast<int>(below(rng, 3));
    v.kind =
        below(rng, 2) == 0 ? VibrationQuantity::DisplacementUm : VibrationQuantity::AccelerationMS2;
    v.start_time_ns = static_cast<std::int64_t>(below(rng, 1'000'000'000));
    v.rate_hz = 1000.0 * static_cast<double>(1 + below(rng, 50));
    const std::size_t n = below(rng, 24);
    for (std::size_t k = 0; k < n; ++k) v.values.push_back(number(rng));
    b.vibration.push_back(std::move(v));
  }
  return b;
}

constexpr std::array<std::string_view, 21> kJsonFragments = {"{",
                                                             "}",
                                                             "[",
                                                             "]",
                                                             ",",
                                                             ":",
                                                             "\"",
                                                             "null",
                                                             "\"NaN\"",
                                                             "1e400",
                                                             "-1",
                                                             "\"x\"",
                                                             "\\u0000",
                                                             "\\ud800",
                                                             "\"18446744073709551616\"",
                                                             "{}",
                                                             "[{}]",
                                                             "true",
                                                             "\"kind\": \"VELOCITY\"",
                                                             "\"axis\": 4294967296",
                                                             "\"timeNs\": \"9223372036854775808\""};

// Bytes a protobuf parser reads with meaning: tags of this schema, varint continuations, limits.
constexpr std::array<char, 10> kWireBytes = {'\x00', '\x01', '\x08', '\x0a', '\x12',
                                             '\x1a', '\x22', '\x7f', '\x80', '\xff'};

// Numbers a JSON batch may hold in place of another: ordinary, extreme, out of range, quoted.
constexpr std::array<std::string_view, 16> kJsonNumbers = {"0",
                                                           "-0",
                                                           "1",
                                                           "2",
                                                           "3",
                                                           "-1",
                                                           "7",
                                                           "0.5",
                                                           "1e308",
                                                           "4294967295",
                                                           "4294967296",
                                                           R"("NaN")",
                                                           R"("-Infinity")",
                                                           R"("9223372036854775807")",
                                                           R"("-9223372036854775809")",
                                                           "1e400"};

// A run of digits (with sign, point and exponent) in `s`, as [begin, end); {0, 0} when none.
std::pair<std::size_t, std::size_t> someNumber(std::mt19937& rng, const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> numbers;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!(s[i] == '-' || (s[i] >= '0' && s[i] <= '9'))) continue;
    std::size_t j = i + 1;
    while (j < s.size() && ((s[j] >= '0' && s[j] <= '9') || s[j] == '.' || s[j] == 'e' ||
                            s[j] == 'E' || s[j] == '+' || s[j] == '-')) {
      ++j;
    }
    numbers.emplace_back(i, j);
    i = j;
  }
  return numbers.empty() ? std::pair<std::size_t, std::size_t>{0, 0}
                         : numbers[below(rng, numbers.size())];
}

void mutate(std::mt19937& rng, std::string& s, bool json) {
  const std::size_t op = below(rng, json ? 22 : 16);
  if (s.empty()) {
    s = json ? std::string(kJsonFragments[below(rng, kJsonFragments.size())])
             : std::string(1, kWireBytes[below(rng, kWireBytes.size())]);
    return;
  }
  if (op >= 16) {  // JSON: replace a number (often still a batch, so its values get checked)
    const auto [b, e] = someNumber(rng, s);
    if (e > b) s.replace(b, e - b, kJsonNumbers[below(rng, kJsonNumbers.size())]);
    return;
  }
  const std::size_t pos = below(rng, s.size());
  if (op < 3) {  // flip a bit
    s[pos] = static_cast<char>(static_cast<unsigned char>(s[pos]) ^ (1u << below(rng, 8)));
  } else if (op < 5) {  // replace a byte with any byte, or one that means something
    s[pos] = below(rng, 2) == 0 ? static_cast<char>(below(rng, 256))
                                : kWireBytes[below(rng, kWireBytes.size())];
  } else if (op < 7) {  // truncate
    s.resize(pos);
  } else if (op < 9) {  // insert random bytes
    std::string bytes(1 + below(rng, 8), '\0');
    for (char& c : bytes) c = static_cast<char>(below(rng, 256));
    s.insert(pos, bytes);
  } else if (op < 11) {  // insert a fragment of meaning
    if (json) {
      s.insert(pos, kJsonFragments[below(rng, kJsonFragments.size())]);
    } else {
      s.insert(s.begin() + static_cast<std::ptrdiff_t>(pos),
               kWireBytes[below(rng, kWireBytes.size())]);
    }
  } else if (op < 13) {  // delete a span
    s.erase(pos, 1 + below(rng, 16));
  } else {  // duplicate a span (repeats samples, series, fields)
    const std::size_t len = 1 + below(rng, std::min<std::size_t>(200, s.size() - pos));
    s.insert(pos + len, s.substr(pos, len));
  }
}

// `batch` with every -0 made 0 and every NaN the quiet NaN: what a trip through JSON keeps.
SampleBatch plainZerosAndNaNs(SampleBatch batch) {
  const auto plain = [](double& v) {
    if (v == 0.0) v = 0.0;
    if (std::isnan(v)) v = std::numeric_limits<double>::quiet_NaN();
  };
  for (TrajectorySample& s : batch.trajectory) {
    for (int k = 0; k < 3; ++k) plain(s.position_mm[k]);
    if (s.axis) {
      for (int k = 0; k < 3; ++k) plain((*s.axis)[k]);
    }
    if (s.spindle_angle_rad) plain(*s.spindle_angle_rad);
  }
  for (VibrationSeries& v : batch.vibration) {
    plain(v.rate_hz);
    for (double& x : v.values) plain(x);
  }
  return batch;
}

struct Tally {
  int loaded = 0, refused = 0, failures = 0;
};

// One call: a batch or an error with a message; a batch writes back to a fixed point.
void check(const Result<SampleBatch>& r, const char* parser, int mutant, const std::string& input,
           Tally& tally) {
  const auto fail = [&](const std::string& what) {
    ++tally.failures;
    std::string shown = input.substr(0, 400);
    for (char& c : shown) {
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '.';
    }
    ADD_FAILURE() << parser << ", mutant " << mutant << ": " << what << " for " << input.size()
                  << " bytes: " << shown;
  };
  if (!r.ok()) {
    ++tally.refused;
    if (r.error().message.empty()) fail("an error without a message");
    return;
  }
  ++tally.loaded;
  const std::string bytes = serializeSampleBatch(*r);
  const auto again = parseSampleBatch(bytes);
  if (!again.ok()) {
    fail("its own bytes do not load: " + again.error().message);
    return;
  }
  if (serializeSampleBatch(*again) != bytes) fail("its bytes load to different bytes");
  // Through JSON the same batch, but for the sign of zeros and the payload of NaNs.
  const auto from_json = loadSampleBatchJson(sampleBatchJson(*r));
  if (!from_json.ok()) {
    fail("its own JSON does not load: " + from_json.error().message);
  } else if (serializeSampleBatch(*from_json) != serializeSampleBatch(plainZerosAndNaNs(*r))) {
    fail("its JSON loads to a different batch: " + sampleBatchJson(*from_json));
  }
}

TEST(SampleFuzz, SeedsLoad) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < 8; ++i) {
    const SampleBatch batch = randomBatch(rng);
    const auto binary = parseSampleBatch(serializeSampleBatch(batch));
    ASSERT_TRUE(binary.ok()) << binary.error().message;
    EXPECT_EQ(serializeSampleBatch(*binary), serializeSampleBatch(batch));
    const auto json = loadSampleBatchJson(sampleBatchJson(batch));
    ASSERT_TRUE(json.ok()) << json.error().message;
    EXPECT_EQ(serializeSampleBatch(*json), serializeSampleBatch(plainZerosAndNaNs(batch)));
  }
}

TEST(SampleFuzz, MutantsLoadOrFailWithAMessage) {
  // The parsers log strings that are not UTF-8 to stderr; thousands of lines say nothing here.
  const google::protobuf::LogSilencer quiet;
  const auto seed = static_cast<std::uint32_t>(envOr("DEXTWIN_SAMPLE_FUZZ_SEED", kSeed));
  const int mutants = static_cast<int>(envOr("DEXTWIN_SAMPLE_FUZZ_MUTANTS", kMutants));
  std::mt19937 rng(seed);
  std::vector<std::string> binary_seeds, json_seeds;
  for (int i = 0; i < 8; ++i) {
    const SampleBatch batch = randomBatch(rng);
    binary_seeds.push_back(serializeSampleBatch(batch));
    json_seeds.push_back(sampleBatchJson(batch));
  }
  json_seeds.push_back(R"({"producer_id": "hand", "sequence": 3, "trajectory": [
      {"time_ns": "1", "tool_id": 1, "position_mm": {"x": 1, "y": 2, "z": 3},
       "axis": {"z": 1}, "spindle_angle_rad": 0}],
    "vibration": [{"kind": "DISPLACEMENT_UM", "axis": 2, "rate_hz": 1e3, "values": [1, 2]}]})");

  const auto start = std::chrono::steady_clock::now();
  Tally binary, json, cross;
  int run = 0;
  for (; run < mutants && binary.failures + json.failures + cross.failures < 10; ++run) {
    if (std::chrono::steady_clock::now() - start > kBudget) break;
    std::string b = binary_seeds[below(rng, binary_seeds.size())];
    std::string j = json_seeds[below(rng, json_seeds.size())];
    const std::size_t edits = 1 + below(rng, 2);
    for (std::size_t e = 0; e < edits; ++e) {
      mutate(rng, b, false);
      mutate(rng, j, true);
    }
    check(parseSampleBatch(b), "parseSampleBatch", run, b, binary);
    check(loadSampleBatchJson(j), "loadSampleBatchJson", run, j, json);
    // Each parser on the other's input: almost always refused, never a crash.
    check(parseSampleBatch(j), "parseSampleBatch (JSON input)", run, j, cross);
    check(loadSampleBatchJson(b), "loadSampleBatchJson (binary input)", run, b, cross);
  }
  // Worth something only when both outcomes occur often (fixed seed: the same counts each run).
  EXPECT_GT(binary.loaded, run / 10);
  EXPECT_GT(binary.refused, run / 10);
  EXPECT_GT(json.loaded, run / 20);
  EXPECT_GT(json.refused, run / 2);
  EXPECT_GE(run, std::min(mutants, 500));  // the time budget leaves a real run
  std::printf(
      "sample fuzz (seed %u): %d mutants each; binary %d loaded, %d refused; JSON %d loaded, %d "
      "refused; crossed %d loaded, %d refused\n",
      seed, run, binary.loaded, binary.refused, json.loaded, json.refused, cross.loaded,
      cross.refused);
}

}  // namespace
}  // namespace dextwin::sim
