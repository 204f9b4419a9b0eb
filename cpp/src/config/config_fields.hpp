// Internal to the configuration (config.cpp, config_yaml.cpp,
// config_emit.cpp): the one list of every configuration key, its dotted
// YAML path and the field that holds it, and the YAML helpers the three
// files share.
//
// ForEachField(f, c...) calls f(path, c.field...) once per key, in the
// order of docs/config.md, for any number of configurations (zero: paths
// only; one: read or write; two: compare). Strings where YAML null means
// "unset" (the raster paths) are passed wrapped in NullableString.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>
#include <vector>

#include "uavrelay/config/config.hpp"

namespace uavrelay::config_internal {

template <typename S>  // std::string or const std::string
struct NullableString {
  S& value;
};
template <typename S>
NullableString<S> Nullable(S& s) {
  return NullableString<S>{s};
}

template <typename F, typename... C>
void ForEachField(F&& f, C&... c) {
  f("seed", c.seed...);
  f("env.area_m", c.env.area_m...);
  f("env.grid.cells", c.env.cells...);
  f("env.terrain.source", c.env.terrain.source...);
  f("env.terrain.relief_m", c.env.terrain.relief_m...);
  f("env.terrain.forest_fraction", c.env.terrain.forest_fraction...);
  f("env.terrain.seed", c.env.terrain.seed...);
  f("env.terrain.dem_path", Nullable(c.env.terrain.dem_path)...);
  f("env.terrain.forest_path", Nullable(c.env.terrain.forest_path)...);
  f("env.terrain.forest_classes", c.env.terrain.forest_classes...);
  f("env.terrain.forest_resampling", c.env.terrain.forest_resampling...);
  f("env.terrain.center", c.env.terrain.center...);
  f("env.terrain.center_is_lonlat", c.env.terrain.center_is_lonlat...);
  f("env.terrain.pool_size", c.env.terrain.pool_size...);
  f("env.terrain.split", c.env.terrain.split...);
  f("env.terrain.heldout_fraction", c.env.terrain.heldout_fraction...);
  f("env.radio.carrier_hz", c.env.radio.carrier_hz...);
  f("env.radio.diffraction", c.env.radio.diffraction...);
  f("env.radio.earth_k", c.env.radio.earth_k...);
  f("env.radio.forest_loss_db", c.env.radio.forest_loss_db...);
  f("env.radio.canopy_height_m", c.env.radio.canopy_height_m...);
  f("env.users.count", c.env.users.count...);
  f("env.users.height_m", c.env.users.height_m...);
  f("env.users.max_spread_m", c.env.users.max_spread_m...);
  f("env.users.min_count", c.env.users.min_count...);
  f("env.users.min_spread_m", c.env.users.min_spread_m...);
  f("env.users.layout", c.env.users.layout...);
  f("env.users.clusters", c.env.users.clusters...);
  f("env.users.cluster_radius_m", c.env.users.cluster_radius_m...);
  f("env.users.mobility", c.env.users.mobility...);
  f("env.users.speed_m_per_step", c.env.users.speed_m_per_step...);
  f("env.users.min_speed_m_s", c.env.users.min_speed_m_s...);
  f("env.users.max_speed_m_s", c.env.users.max_speed_m_s...);
  f("env.users.pause_s", c.env.users.pause_s...);
  f("env.users.gauss_markov_alpha", c.env.users.gauss_markov_alpha...);
  f("env.users.gauss_markov_speed_std_m_s", c.env.users.gauss_markov_speed_std_m_s...);
  f("env.users.gauss_markov_direction_std_rad", c.env.users.gauss_markov_direction_std_rad...);
  f("env.bs.height_m", c.env.bs.height_m...);
  f("env.bs.power_dbm", c.env.bs.power_dbm...);
  f("env.bs.placement", c.env.bs.placement...);
  f("env.bs.edge_margin_m", c.env.bs.edge_margin_m...);
  f("env.uavs.count", c.env.uavs.count...);
  f("env.uavs.power_dbm", c.env.uavs.power_dbm...);
  f("env.uavs.min_height_m", c.env.uavs.min_height_m...);
  f("env.uavs.max_height_m", c.env.uavs.max_height_m...);
  f("env.uavs.start", c.env.uavs.start...);
  f("env.uavs.start_height_m", c.env.uavs.start_height_m...);
  f("env.uavs.min_separation_m", c.env.uavs.min_separation_m...);
  f("env.movement.max_horizontal_m", c.env.movement.max_horizontal_m...);
  f("env.movement.max_vertical_m", c.env.movement.max_vertical_m...);
  f("env.action.base", c.env.action.base...);
  f("env.action.residual_scale", c.env.action.residual_scale...);
  f("env.episode.steps", c.env.episode.steps...);
  f("env.episode.step_duration_s", c.env.episode.step_duration_s...);
  f("env.scenario.redraw", c.env.scenario.redraw...);
  f("env.scenario.split", c.env.scenario.split...);
  f("env.reward.c1", c.env.reward.c1...);
  f("env.reward.c2", c.env.reward.c2...);
  f("env.reward.c3", c.env.reward.c3...);
  f("env.reward.r1", c.env.reward.r1...);
  f("env.reward.r2", c.env.reward.r2...);
  f("env.reward.r3", c.env.reward.r3...);
  f("env.reward.oracle_margin_db", c.env.reward.oracle_margin_db...);
  f("env.reward.backhaul_min_dbm", c.env.reward.backhaul_min_dbm...);
  f("env.reward.backhaul_penalty", c.env.reward.backhaul_penalty...);
  f("env.reward.separation_penalty", c.env.reward.separation_penalty...);
  f("env.observation.mode", c.env.observation.mode...);
  f("env.observation.min_dbm", c.env.observation.min_dbm...);
  f("env.observation.max_dbm", c.env.observation.max_dbm...);
  f("env.observation.coverage_threshold_dbm", c.env.observation.coverage_threshold_dbm...);
  f("env.observation.channels", c.env.observation.channels...);
  f("env.observation.centered", c.env.observation.centered...);
  f("env.observation.vector", c.env.observation.vector...);
  f("env.observation.vector_history", c.env.observation.vector_history...);
  f("env.observation.user_noise_m", c.env.observation.user_noise_m...);
  f("env.observation.user_noise_redraw", c.env.observation.user_noise_redraw...);
  f("env.observation.oracle_hint", c.env.observation.oracle_hint...);
  f("env.observation.oracle_hint_lead", c.env.observation.oracle_hint_lead...);
  f("env.observation.oracle_hint_search", c.env.observation.oracle_hint_search...);
  f("env.observation.oracle_hint_moves", c.env.observation.oracle_hint_moves...);
  f("env.observation.oracle_hint_samples", c.env.observation.oracle_hint_samples...);
  f("env.observation.oracle_hint_spread_m", c.env.observation.oracle_hint_spread_m...);
  f("env.observation.oracle_hint_margin_db", c.env.observation.oracle_hint_margin_db...);
  f("env.observation.oracle_hint_ties", c.env.observation.oracle_hint_ties...);
  f("env.observation.oracle_hint_tie_hits", c.env.observation.oracle_hint_tie_hits...);
  f("env.pca.mode", c.env.pca.mode...);
  f("env.pca.n_components", c.env.pca.n_components...);
  f("env.pca.fraction", c.env.pca.fraction...);
  f("env.pca.variance", c.env.pca.variance...);
  f("env.pca.stack_depth", c.env.pca.stack_depth...);
  f("env.pca.fit_batch_maps", c.env.pca.fit_batch_maps...);
  f("env.pca.warmup_maps", c.env.pca.warmup_maps...);
  f("env.pca.fit_while_acting", c.env.pca.fit_while_acting...);
}

// yaml-cpp's LoadAll and Load behind a guard against input its parser
// never returns on (config_yaml_guard.cpp); they throw YAML::Exception.
std::vector<YAML::Node> LoadYamlDocuments(const std::string& text);
YAML::Node LoadYamlValue(const std::string& text);  // the first document

// Deepest nesting accepted inside an extra section, and the most nodes one
// may hold once aliases are resolved (a guard against alias bombs and
// self-referencing anchors, which yaml-cpp builds as cycles).
inline constexpr int kMaxSectionDepth = 64;
inline constexpr long kMaxSectionNodes = 100000;

// Throws std::invalid_argument naming `path` when `node` nests deeper than
// kMaxSectionDepth or holds more than kMaxSectionNodes nodes.
void CheckSectionSize(const YAML::Node& node, const std::string& path);

// Parses the stored text of an extra section (checked as above); throws
// std::invalid_argument naming the section when it is not valid YAML.
YAML::Node ParseSectionText(const std::string& name, const std::string& text);

// Canonical YAML text of a section node (what extra_sections stores), so
// that equal content gives equal text whichever way it was written:
// aliases resolved, mappings in block style, collections of scalars in
// flow style, plain scalars in one spelling (null, true / false, decimal
// integers, floats as FormatYamlDouble writes them), strings plain when
// PlainSafe, else double-quoted. Key order is kept. Throws
// std::invalid_argument naming `path` for text that is not UTF-8.
std::string SectionText(const YAML::Node& node, const std::string& path);

// The names of config.extra_sections in the order they are written: those
// of ExtraConfigSections first, then any other (which Validate rejects)
// (config_emit.cpp).
std::vector<std::string> ExtraSectionOrder(const Config& config);

// Emits a node as SectionText does, into an emitter (config_emit.cpp).
void EmitNode(YAML::Emitter& out, const YAML::Node& node);

// Whether path is a key of the typed configuration ("env.grid.cells"), or
// a section holding keys ("env", "env.grid"; "" is the root).
bool IsField(const std::string& path);
bool IsSection(const std::string& path);
// " (did you mean env.grid.cells?)" for an unknown key within edit
// distance 2 of a known one, else the keys with the same last component,
// else "".
std::string Suggestion(const std::string& path);

// YAML 1.2 core integers ([-+]?[0-9]+) and floats
// ([-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?), the forms the
// readers accept (and .inf, .nan).
bool IsYamlInteger(std::string_view s);
bool IsYamlReal(std::string_view s);
// A double as YAML both 1.1 and 1.2 readers take for that float: the
// shortest round-trip digits, always with a '.' ("28000.0", "1.0e-05"),
// .nan, .inf, -.inf.
std::string FormatYamlDouble(double v);
// Whether a string can be written plain: no YAML reader could take it for
// a number, bool or null (letters, digits, "_./-", not starting with a
// digit, '.' or '-'; not true, no, null, ...).
bool PlainSafe(const std::string& s);

// Whether s is well-formed UTF-8; s with control characters and malformed
// bytes escaped (\n, \xff), cut after max_chars, for messages.
bool IsUtf8(std::string_view s);
std::string Printable(std::string_view s, std::size_t max_chars);

}  // namespace uavrelay::config_internal
