#pragma once
// Reading a subject's body model from YAML. Format: docs/body-model.md; every key is explained
// in config/body/default.yaml.

#include <string>

#include "twistmocap/core/body/body_model.hpp"

namespace twistmocap::io {

/// Reads and parses a body-model file. Throws InputError ("file:line: what") when the file
/// cannot be read or parse_body_model rejects it.
BodyModel load_body_model(const std::string& path);

/// Parses body-model YAML text; source_name is used in error positions ("source:line").
/// The result is make_body_model(height_m, measured lengths and widths, subject) with the
/// optional tree and joint-centre overrides applied, and passes validate().
/// Throws InputError for: malformed YAML, unknown or duplicate keys, unknown segment / joint
/// names, an unknown parent, a cycle in the tree, a length or width that is not > 0, a value
/// that is not a number, a missing height_m, and a model that fails validate().
BodyModel parse_body_model(const std::string& yaml_text, const std::string& source_name);

}  // namespace twistmocap::io
