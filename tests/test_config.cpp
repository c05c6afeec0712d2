// Config loading: defaults, --set overrides, and every kind of bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "usvs/Config.h"
#include "usvs/Error.h"

using namespace usvs;
namespace fs = std::filesystem;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const char* dir = std::getenv("USVS_TEST_DATA");
  const fs::path path = fs::path(dir ? dir : fs::temp_directory_path().string()) / name;
  std::ofstream(path) << text;
  return path.string();
}

/** The message of the InputError that loading throws ("" when it loads). No file: ctest
 *  runs the cases in parallel processes. */
std::string loadError(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  try {
    loadConfigText(yaml, "bad_config.yaml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kModel = "model: {kind: ellipsoid, center_mm: [0, 40, 0], semi_axes_mm: [20, 12, 10]}\n";

}  // namespace

TEST(Config, DefaultConfigLoadsInSI) {
  const Config c = loadConfig(defaultConfigPath());
  EXPECT_EQ(c.object.shape, ShapeKind::egg);
  EXPECT_NEAR(c.object.center_m.y(), 0.040, 1e-12);
  EXPECT_NEAR(c.servo.gain, 0.3, 1e-12);
  EXPECT_NEAR(c.servo.rate_hz, 25, 1e-12);
  EXPECT_NEAR(c.image.pixel_m, 0.2e-3, 1e-15);
  EXPECT_NEAR(c.ultrasound.center_frequency_hz, 7.5e6, 1e-6);
}

TEST(Config, SetOverridesByDottedPath) {
  const Config c = loadConfig(defaultConfigPath(), {"servo.gain=0.1", "probe.initial.position_mm=[5,-3,4]",
                                                    "object.shape=lobed", "probe.desired.rotation_deg=[90, 0, 0]"});
  EXPECT_NEAR(c.servo.gain, 0.1, 1e-12);
  EXPECT_NEAR(c.probe.initial.t_m.y(), -3e-3, 1e-15);
  EXPECT_NEAR(c.probe.desired.thetau_rad.x(), M_PI / 2, 1e-12);
  EXPECT_EQ(c.object.shape, ShapeKind::lobed);
  EXPECT_EQ(c.servo.interaction, InteractionKind::current);
  EXPECT_EQ(loadConfig(defaultConfigPath(), {"servo.interaction=mean"}).servo.interaction, InteractionKind::mean);
}

/** Every name of a choice key parses to its enum value, in order, and is written back as it was spelled. */
template <class E>
void expectChoiceRoundTrip(const std::string& key, E (*get)(const Config&)) {
  const auto& names = ChoiceNames<E>::names;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Config c = loadConfig(defaultConfigPath(), {key + "=" + names[i]});
    EXPECT_EQ(get(c), static_cast<E>(i)) << key << " " << names[i];
    EXPECT_STREQ(toString(get(c)), names[i]);
    EXPECT_NE(toYaml(c).find(std::string("\"") + names[i] + "\""), std::string::npos) << key << " " << names[i];
  }
}

TEST(Config, ChoicesParseToTheirEnumsAndBack) {
  expectChoiceRoundTrip<ContrastKind>("contour.contrast", [](const Config& c) { return c.contour.contrast; });
  expectChoiceRoundTrip<IntensityKind>("contour.intensity", [](const Config& c) { return c.contour.intensity; });
  expectChoiceRoundTrip<DropKind>("faults.drop_kind", [](const Config& c) { return c.faults.drop_kind; });
  expectChoiceRoundTrip<ShapeKind>("object.shape", [](const Config& c) { return c.object.shape; });
  expectChoiceRoundTrip<FeatureSet>("servo.features", [](const Config& c) { return c.servo.features; });
}

TEST(Config, FeaturesAreFiveByDefaultAndSixOnRequest) {
  const Config five = loadConfig(defaultConfigPath());
  EXPECT_EQ(five.servo.features, FeatureSet::five);
  EXPECT_EQ(featureCount(five.servo.features), 5);
  const Config six = loadConfig(defaultConfigPath(), {"servo.features=six", "servo.convergence.skew=0.002"});
  EXPECT_EQ(featureCount(six.servo.features), 6);
  EXPECT_DOUBLE_EQ(six.servo.convergence.skew, 0.002);
}

TEST(Config, ContourLengthsAreInMillimetresAndTheFormerPixelKeysAreAliases) {
  const Config c = loadConfig(defaultConfigPath());
  EXPECT_NEAR(c.contour.smoothing_m, 0.4e-3, 1e-15);
  // At 0.2 mm the defaults are the contour's defaults in pixels.
  const ContourParameters p = c.contour.inPixels(0.2e-3), d;
  EXPECT_NEAR(p.smoothing_px, d.smoothing_px, 1e-12);
  EXPECT_NEAR(p.psf_sigma_px, d.psf_sigma_px, 1e-12);
  EXPECT_NEAR(p.region_weight_px, d.region_weight_px, 1e-12);
  EXPECT_NEAR(p.band_px, d.band_px, 1e-12);
  EXPECT_NEAR(p.capture_tolerance_px, d.capture_tolerance_px, 1e-12);
  EXPECT_NEAR(p.tolerance_px, d.tolerance_px, 1e-12);
  EXPECT_NEAR(p.min_radius_px, d.min_radius_px, 1e-12);
  EXPECT_NEAR(p.init_smoothing_px, d.init_smoothing_px, 1e-12);
  EXPECT_NEAR(p.edge_fit.sigma_px, d.edge_fit.sigma_px, 1e-12);
  EXPECT_EQ(p.edge_fit.step_px, d.edge_fit.step_px);  // exactly: the same samples as before the key
  // One config, two pixel sizes: the same lengths in mm.
  EXPECT_NEAR(c.contour.inPixels(0.05e-3).band_px, 32, 1e-9);
  EXPECT_NEAR(c.contour.inPixels(0.05e-3).edge_fit.step_px, 2, 1e-9);
  EXPECT_EQ(c.contour.inPixels(0.3e-3).edge_fit.step_px, kMinEdgeStepPx);  // never under half a pixel
  // A former key in pixels, converted with image.pixel_mm.
  const Config a = loadConfig(defaultConfigPath(), {"image.pixel_mm=0.1", "contour.band_px=10"});
  EXPECT_NEAR(a.contour.band_m, 1.0e-3, 1e-15);
  EXPECT_NE(toYaml(a).find("band_mm: 1"), std::string::npos);
  EXPECT_EQ(toYaml(a).find("band_px"), std::string::npos);
  const Config e = loadConfig(defaultConfigPath(), {"contour.edge_fit.sigma_px=1"});
  EXPECT_NEAR(e.contour.edge_fit.sigma_m, 0.2e-3, 1e-15);
}

TEST(Config, TeachSeedIsEmptyAPointOrACircle) {
  EXPECT_TRUE(loadConfig(defaultConfigPath()).contour.teach_seed_px.empty());
  EXPECT_EQ(loadConfig(defaultConfigPath(), {"contour.teach_seed_px=[10, 20]"}).contour.teach_seed_px,
            (std::vector<double>{10, 20}));
  EXPECT_EQ(loadConfig(defaultConfigPath(), {"contour.teach_seed_px=[10, 20, 5]"}).contour.teach_seed_px,
            (std::vector<double>{10, 20, 5}));
}

TEST(Config, YamlOfTheConfigLoadsBackToTheSameConfig) {
  const Config a = loadConfig(defaultConfigPath(), {"servo.gain=0.123", "seed=42"});
  const Config b = loadConfig(writeTemp("roundtrip.yaml", toYaml(a)));
  EXPECT_EQ(toYaml(a), toYaml(b));
  EXPECT_NEAR(b.servo.gain, 0.123, 1e-12);
  EXPECT_EQ(b.seed, 42u);
}

TEST(Config, VolumeKeyDependsOnVolumeParametersOnly) {
  const Config a = loadConfig(defaultConfigPath());
  EXPECT_EQ(volumeKeyYaml(a), volumeKeyYaml(loadConfig(defaultConfigPath(), {"servo.gain=0.2"})));
  EXPECT_EQ(volumeKeyYaml(a), volumeKeyYaml(loadConfig(defaultConfigPath(), {"ultrasound.frame_noise_gray=0"})));
  EXPECT_NE(volumeKeyYaml(a), volumeKeyYaml(loadConfig(defaultConfigPath(), {"seed=2"})));
  EXPECT_NE(volumeKeyYaml(a), volumeKeyYaml(loadConfig(defaultConfigPath(), {"object.egg_k=0.2"})));
}

struct BadCase {
  const char* name;
  std::string yaml;
  std::vector<std::string> overrides;
  std::vector<std::string> message_has;  ///< the key and what was expected
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadConfig : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadConfig, StopsWithAMessageNamingFileKeyAndExpectation) {
  const BadCase& c = GetParam();
  const std::string message = loadError(c.yaml, c.overrides);
  ASSERT_FALSE(message.empty()) << c.name << " loaded without error";
  for (const auto& part : c.message_has) EXPECT_NE(message.find(part), std::string::npos) << c.name << ": " << message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadConfig,
    ::testing::Values(
        BadCase{"malformed_yaml", "servo: {gain: [0.3\n", {}, {"bad_config.yaml", "valid YAML", "line"}},
        BadCase{"unknown_top_key", std::string(kModel) + "sevro: {gain: 1}\n", {}, {"sevro", "unknown key"}},
        BadCase{"unknown_nested_key", std::string(kModel) + "servo: {gian: 1}\n", {}, {"servo.gian", "gain"}},
        BadCase{"wrong_type", std::string(kModel) + "servo: {gain: fast}\n", {}, {"servo.gain", "number", "fast"}},
        BadCase{"nan", std::string(kModel) + "servo: {gain: .nan}\n", {}, {"servo.gain", "finite"}},
        BadCase{"infinite", std::string(kModel) + "image: {pixel_mm: .inf}\n", {}, {"image.pixel_mm", "finite"}},
        BadCase{"zero_gain", std::string(kModel) + "servo: {gain: 0}\n", {}, {"servo.gain", "> 0"}},
        BadCase{"negative_gain", std::string(kModel) + "servo: {gain: -0.3}\n", {}, {"servo.gain", "> 0"}},
        BadCase{"zero_rate", std::string(kModel) + "servo: {rate_hz: 0}\n", {}, {"servo.rate_hz", "[0.1"}},
        BadCase{"negative_size", std::string(kModel) + "image: {width_px: -5}\n", {}, {"image.width_px", "integer"}},
        BadCase{"fractional_size", std::string(kModel) + "image: {height_px: 12.5}\n", {}, {"image.height_px"}},
        BadCase{"zero_axes",
                "model: {kind: ellipsoid, center_mm: [0,40,0], semi_axes_mm: [20, 0, 10]}\n",
                {},
                {"model.semi_axes_mm", "3 numbers"}},
        BadCase{"short_vector", std::string(kModel) + "object: {center_mm: [0, 40]}\n", {}, {"object.center_mm", "3"}},
        BadCase{"bad_choice", std::string(kModel) + "object: {shape: cube}\n", {}, {"object.shape", "egg", "cube"}},
        BadCase{"section_not_map", std::string(kModel) + "servo: 3\n", {}, {"servo", "mapping"}},
        BadCase{"model_missing", "servo: {gain: 0.3}\n", {}, {"model.center_mm", "ellipsoid"}},
        BadCase{"empty_value", std::string(kModel) + "servo: {gain: }\n", {}, {"servo.gain"}},
        BadCase{"negative_seed", std::string(kModel) + "seed: -1\n", {}, {"seed", "non-negative"}},
        BadCase{"inverted_extent",
                std::string(kModel) + "volume: {min_mm: [0,0,0], max_mm: [1,-1,1]}\n",
                {},
                {"volume.max_mm"}},
        BadCase{"bad_interaction",
                std::string(kModel) + "servo: {interaction: inverse}\n",
                {},
                {"servo.interaction", "current desired mean", "inverse"}},
        BadCase{"bad_features",
                std::string(kModel) + "servo: {features: seven}\n",
                {},
                {"servo.features", "five six", "seven"}},
        BadCase{"zero_skew_tolerance",
                std::string(kModel) + "servo: {convergence: {skew: 0}}\n",
                {},
                {"servo.convergence.skew", "> 0"}},
        BadCase{"bad_plane_search_method",
                std::string(kModel) + "servo: {plane_search: {method: speckle}}\n",
                {},
                {"servo.plane_search.method", "none ncc", "speckle"}},
        BadCase{"min_ncc_above_one",
                std::string(kModel) + "servo: {plane_search: {min_ncc: 1.5}}\n",
                {},
                {"servo.plane_search.min_ncc", "[0, 1]", "1.5"}},
        BadCase{"desired_interaction_online",
                "model: {kind: online}\nservo: {interaction: desired}\n",
                {},
                {"servo.interaction", "model.kind online"}},
        BadCase{"contour_samples_below_4h",
                std::string(kModel) + "contour: {harmonics: 8, samples: 31}\n",
                {},
                {"bad_config.yaml: contour.samples", "4 × contour.harmonics = 32", "31"}},
        BadCase{"length_and_its_former_key",
                std::string(kModel) + "contour: {band_mm: 1.6, band_px: 8}\n",
                {},
                {"contour.band_px", "only one of band_mm and band_px"}},
        BadCase{"former_key_out_of_range",
                std::string(kModel) + "contour: {smoothing_px: 100}\n",
                {},
                {"contour.smoothing_px", "smoothing_mm", "[0, 10]", "100"}},
        BadCase{"negative_capture_band_ratio",
                std::string(kModel) + "contour: {capture_band_ratio: -1}\n",
                {},
                {"contour.capture_band_ratio", "[0, 10]", "-1"}},
        BadCase{"capture_mean_harmonics_beyond_16",
                std::string(kModel) + "contour: {capture_mean_harmonics: 17}\n",
                {},
                {"contour.capture_mean_harmonics", "an integer in [0, 16]", "17"}},
        BadCase{"teach_seed_of_one_number",
                std::string(kModel) + "contour: {teach_seed_px: [10]}\n",
                {},
                {"contour.teach_seed_px", "0 or 2 or 3 numbers"}},
        BadCase{"start_from_no_seed",
                std::string(kModel) + "contour: {start: seed}\n",
                {},
                {"contour.start", "automatic when contour.teach_seed_px is []", "seed"}},
        BadCase{"teach_seed_without_radius",
                std::string(kModel) + "contour: {teach_seed_px: [10, 20, 0]}\n",
                {},
                {"contour.teach_seed_px", "radius r > 0"}},
        BadCase{"file_source_without_path", std::string(kModel) + "volume: {source: mhd}\n", {}, {"volume.path"}},
        BadCase{"set_unknown_key", kModel, {"servo.speed=1"}, {"--set servo.speed", "unknown key"}},
        BadCase{"set_bad_value", kModel, {"servo.gain=-1"}, {"--set servo.gain", "> 0"}},
        BadCase{"set_without_equals", kModel, {"servo.gain"}, {"--set servo.gain", "KEY=VALUE"}},
        BadCase{"set_through_value", kModel, {"servo.gain.x=1"}, {"--set servo.gain.x", "mapping"}},
        BadCase{"top_level_list", "- 1\n- 2\n", {}, {"mapping"}}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(Config, MissingFileNamesIt) {
  try {
    loadConfig("/nonexistent/usvs.yaml");
    FAIL() << "loaded a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/usvs.yaml"), std::string::npos);
  }
}
