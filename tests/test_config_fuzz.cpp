// The config loader on ≥ 10,000 randomly mutated configs: every one either loads
// or stops with an InputError; nothing else escapes, nothing crashes.
#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "usvs/Config.h"
#include "usvs/Error.h"

using namespace usvs;

namespace {

std::string defaultText() {
  std::ifstream in(defaultConfigPath());
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/** One random edit: flip, delete or insert a character, or splice in a YAML token. */
void mutate(std::string& text, std::mt19937& rng) {
  static const char* tokens[] = {"-",    ":",  "[",    "]",    "{",      "}",      ",",
                                 "#",    "'",  "\"",   "&a",   "*a",     "!!str",  "\n",
                                 "  ",   "\t", "nan",  ".inf", "-.inf",  "1e308",  "-1",
                                 "0",    "~",  "null", "true", "[1, 2]", "{a: 1}", "999999999999999999999",
                                 "0x10", "?",  "|",    ">",    "%YAML"};
  std::uniform_int_distribution<std::size_t> where(0, text.empty() ? 0 : text.size() - 1);
  std::uniform_int_distribution<int> kind(0, 3), byte(1, 255);
  const std::size_t at = where(rng);
  switch (kind(rng)) {
    case 0:
      if (!text.empty()) text[at] = static_cast<char>(byte(rng));
      break;
    case 1:
      if (!text.empty()) text.erase(at, 1 + rng() % 8);
      break;
    case 2: text.insert(at, 1, static_cast<char>(byte(rng))); break;
    default: text.insert(at, tokens[rng() % (sizeof tokens / sizeof *tokens)]);
  }
}

}  // namespace

TEST(ConfigFuzz, TenThousandMutatedConfigsLoadOrFailCleanly) {
  const std::string base = defaultText();
  ASSERT_FALSE(base.empty());
  std::mt19937 rng(2026);
  int loaded = 0, refused = 0;
  for (int n = 0; n < 10000; ++n) {
    std::string text = base;
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) mutate(text, rng);
    try {
      loadConfigText(text, "fuzz.yaml");
      ++loaded;
    } catch (const InputError& e) {
      ASSERT_NE(std::string(e.what()).find("fuzz.yaml"), std::string::npos) << "case " << n << ": " << e.what();
      ++refused;
    } catch (const std::exception& e) {
      FAIL() << "case " << n << " escaped as " << typeid(e).name() << ": " << e.what() << "\n--- config ---\n" << text;
    }
  }
  EXPECT_EQ(loaded + refused, 10000);
  EXPECT_GT(refused, 1000);  // the mutations do break configs
  EXPECT_GT(loaded, 100);    // and some (comments, spacing) do not
}

TEST(ConfigFuzz, MutatedOverridesLoadOrFailCleanly) {
  std::mt19937 rng(7);
  const std::vector<std::string> base{"servo.gain=0.1", "probe.initial.position_mm=[5,-3,4]", "object.shape=lobed",
                                      "image.width_px=128", "seed=3"};
  for (int n = 0; n < 2000; ++n) {
    std::string o = base[rng() % base.size()];
    mutate(o, rng);
    try {
      loadConfig(defaultConfigPath(), {o});
    } catch (const InputError&) {
    } catch (const std::exception& e) {
      FAIL() << "override '" << o << "' escaped: " << e.what();
    }
  }
}
