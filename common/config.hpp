#pragma once
/// JSON input validated against a JSON schema (a subset of draft-07), with defaults injected.
///
/// Supported keywords: type, properties, required, additionalProperties (false or a schema),
/// minimum, maximum, exclusiveMinimum, exclusiveMaximum (numeric form), enum, const, items (one
/// schema), minItems, maxItems, minLength, maxLength, default, oneOf, anyOf, $ref ("#/..." JSON
/// pointer into the root schema, e.g. "#/definitions/NAME"). Annotations (description, title,
/// $schema, $id, $comment, examples, units, definitions) are ignored. Any other keyword in a schema
/// is a schema bug and throws std::logic_error, so a typo never silently switches a check off.
///
/// Errors in the document throw InputError "FILE: at /json/pointer: got VALUE, expected WHAT".
#include <nlohmann/json.hpp>
#include <string>

namespace wovenform::common {

/// Parses the file (parse_json_file: InputError "FILE: line L, column C: <parser message>" on
/// malformed JSON or a missing file), validates it against the schema file, fills defaults from the
/// schema, returns the result.
nlohmann::json load_validated(const std::string& path, const std::string& schema_path);

/// Same on an already-parsed document; `file` is only used in messages.
nlohmann::json validate(const nlohmann::json& doc, const nlohmann::json& schema,
                        const std::string& file);

/// Parses a JSON file: every JSON input of wovenform comes through here. Size and nesting are
/// checked on the raw text first (common/json_text.hpp); InputError "FILE: line L, column C:
/// message; near \"...\" <-- here" (a short quote, never the rest of the file) when malformed,
/// too deep, too large or unreadable; a key twice in one object is an error naming its pointer.
nlohmann::json parse_json_file(const std::string& path);

/// WOVENFORM_SOURCE_DIR "/data/schemas", or $WOVENFORM_DATA_DIR/schemas when that is set.
std::string schema_dir();
/// WOVENFORM_SOURCE_DIR "/data", or $WOVENFORM_DATA_DIR when that is set.
std::string data_dir();

}  // namespace wovenform::common
