#pragma once
// Exhibit variants for the evaluation: an exhibit file (H4's format, configs/exhibits/*.yaml) with
// its virtual object replaced by one of configs/scenarios/objects/*.yaml and selected keys
// overridden (view size, timeline), written as a new self-contained exhibit file. Relative mesh
// paths are made absolute, so the variant can live anywhere (the evaluation's work folder) and its
// content hash (the ground-truth cache key) changes exactly when what it describes changes.
//
// Thread-safety: reentrant.

#include <filesystem>
#include <map>
#include <string>

#include "shared/core/result.hpp"

namespace holo::eval {

struct VariantSpec {
    std::filesystem::path exhibit;        ///< base exhibit file
    std::filesystem::path object;         ///< file with a top-level `virtual_object:`; empty = keep
    /// Dotted keys to set, e.g. {"views.width", "128"}; the value is parsed as YAML.
    std::map<std::string, std::string> overrides;
    std::string name;                     ///< new exhibit name; empty = keep
};

/// Writes the variant to `out` (parents created). An unreadable input or a missing
/// `virtual_object` key is an error naming the file.
Result<void> write_variant(const VariantSpec& spec, const std::filesystem::path& out);

/// Reads a top-level scalar of a YAML file (e.g. "name"), for labels; empty when absent.
std::string yaml_scalar(const std::filesystem::path& file, const std::string& dotted_key);

}  // namespace holo::eval
