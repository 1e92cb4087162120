#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "common/config.hpp"
#include "common/errors.hpp"

using namespace wovenform::common;
using nlohmann::json;

namespace {

/// The message of the InputError that validating `doc` throws (fails the test if none).
std::string error_of(const json& doc, const json& schema) {
  try {
    validate(doc, schema, "scene.json");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << doc.dump();
  return "";
}

const json scene_schema = json::parse(R"({
  "type": "object",
  "additionalProperties": false,
  "required": ["blank"],
  "properties": {
    "blank": {
      "type": "object",
      "additionalProperties": false,
      "required": ["width_mm", "length_mm"],
      "properties": {
        "width_mm": {"type": "number", "exclusiveMinimum": 0},
        "length_mm": {"type": "number", "exclusiveMinimum": 0},
        "elements": {"type": "integer", "minimum": 1, "default": 20}
      }
    },
    "tools": {"type": "array", "minItems": 1, "maxItems": 3,
              "items": {"oneOf": [{"$ref": "#/definitions/sphere"}, {"$ref": "#/definitions/plane"}]}},
    "process": {
      "type": "object",
      "default": {},
      "properties": {
        "time_s": {"type": "number", "minimum": 0, "maximum": 10, "default": 0.1},
        "output": {"type": "object", "default": {}, "properties": {
            "every": {"type": "integer", "default": 5},
            "format": {"enum": ["xdmf", "csv"], "default": "xdmf"}}}
      }
    },
    "name": {"type": ["string", "null"], "minLength": 1},
    "fraction": {"type": "number", "exclusiveMaximum": 1, "minimum": 0},
    "version": {"const": 1},
    "extras": {"type": "object", "additionalProperties": {"type": "number"}}
  },
  "definitions": {
    "sphere": {"type": "object", "additionalProperties": false, "required": ["kind", "radius_mm"],
               "properties": {"kind": {"const": "sphere"},
                              "radius_mm": {"type": "number", "exclusiveMinimum": 0},
                              "friction": {"type": "number", "minimum": 0, "default": 0.2}}},
    "plane": {"type": "object", "additionalProperties": false, "required": ["kind", "z_mm"],
              "properties": {"kind": {"const": "plane"}, "z_mm": {"type": "number"}}}
  }
})");

json good_scene() {
  return json::parse(R"({"blank": {"width_mm": 100, "length_mm": 200},
                         "tools": [{"kind": "sphere", "radius_mm": 5}, {"kind": "plane", "z_mm": 0}]})");
}

}  // namespace

TEST(Config, AcceptsValidDocumentAndInjectsDefaultsRecursively) {
  const json out = validate(good_scene(), scene_schema, "scene.json");
  EXPECT_EQ(out["blank"]["elements"], 20);
  EXPECT_EQ(out["tools"][0]["friction"], 0.2);         // default inside a oneOf branch via $ref
  EXPECT_FALSE(out["tools"][1].contains("friction"));  // the other branch has no such default
  EXPECT_EQ(out["process"]["time_s"], 0.1);            // default {} then its own defaults
  EXPECT_EQ(out["process"]["output"]["every"], 5);     // defaults inside a default
  EXPECT_EQ(out["process"]["output"]["format"], "xdmf");
  // Given values are not overwritten.
  json doc = good_scene();
  doc["process"] = {{"time_s", 2.0}, {"output", {{"every", 7}}}};
  const json out2 = validate(doc, scene_schema, "scene.json");
  EXPECT_EQ(out2["process"]["time_s"], 2.0);
  EXPECT_EQ(out2["process"]["output"]["every"], 7);
  EXPECT_EQ(out2["process"]["output"]["format"], "xdmf");
}

TEST(Config, TypeErrorsNameThePointerAndValue) {
  json doc = good_scene();
  doc["blank"]["width_mm"] = "NaN";
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /blank/width_mm: got \"NaN\", expected a number");
  doc = good_scene();
  doc["blank"]["elements"] = 2.5;
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /blank/elements: got 2.5, expected an integer");
  doc["blank"]["elements"] = 3.0;  // integral float is an integer (draft-06 and later)
  EXPECT_NO_THROW(validate(doc, scene_schema, "scene.json"));
  doc = good_scene();
  doc["blank"]["elements"] = true;
  EXPECT_NE(error_of(doc, scene_schema).find("got true, expected an integer"), std::string::npos);
  doc = good_scene();
  doc["name"] = 3;
  EXPECT_EQ(error_of(doc, scene_schema), "scene.json: at /name: got 3, expected a string or null");
  doc["name"] = nullptr;
  EXPECT_NO_THROW(validate(doc, scene_schema, "scene.json"));
  doc["name"] = "";
  EXPECT_NE(error_of(doc, scene_schema).find("at least 1 characters"), std::string::npos);
  doc = good_scene();
  doc["blank"] = json::array();
  EXPECT_EQ(error_of(doc, scene_schema), "scene.json: at /blank: got [], expected an object");
}

TEST(Config, NumericBounds) {
  json doc = good_scene();
  doc["blank"]["width_mm"] = 0;
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /blank/width_mm: got 0, expected a number > 0");
  doc = good_scene();
  doc["process"] = {{"time_s", -1}};
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /process/time_s: got -1, expected a number >= 0 and <= 10");
  doc["process"] = {{"time_s", 10.5}};
  EXPECT_NE(error_of(doc, scene_schema).find("got 10.5"), std::string::npos);
  doc["process"] = {{"time_s", 10}};
  EXPECT_NO_THROW(validate(doc, scene_schema, "scene.json"));
  doc["process"] = {{"time_s", 0}};
  EXPECT_NO_THROW(validate(doc, scene_schema, "scene.json"));
  doc = good_scene();
  doc["fraction"] = 1;
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /fraction: got 1, expected a number >= 0 and < 1");
  doc["fraction"] = 0.999;
  EXPECT_NO_THROW(validate(doc, scene_schema, "scene.json"));
}

TEST(Config, RequiredAndUnknownKeys) {
  json doc = good_scene();
  doc["blank"].erase("width_mm");
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /blank: got no \"width_mm\", expected a required key \"width_mm\"");
  doc = good_scene();
  doc["blank"]["widht_mm"] = 1;
  const std::string msg = error_of(doc, scene_schema);
  EXPECT_NE(
      msg.find(
          "scene.json: at /blank/widht_mm: got an unknown key \"widht_mm\", expected one of: "),
      std::string::npos)
      << msg;
  EXPECT_NE(msg.find("width_mm"), std::string::npos);
  EXPECT_NE(msg.find("length_mm"), std::string::npos);
  EXPECT_NE(msg.find("did you mean \"width_mm\""), std::string::npos);
  doc = good_scene();  // a misspelt required key: the unknown key (with its suggestion) is reported
  doc["blank"].erase("length_mm");
  doc["blank"]["lenght_mm"] = 2;
  EXPECT_NE(error_of(doc, scene_schema).find("at /blank/lenght_mm: got an unknown key"),
            std::string::npos);
  EXPECT_NE(error_of(doc, scene_schema).find("did you mean \"length_mm\""), std::string::npos);
  EXPECT_EQ(error_of(json::object(), scene_schema),
            "scene.json: at /: got no \"blank\", expected a required key \"blank\"");
  // additionalProperties as a schema
  doc = good_scene();
  doc["extras"] = {{"a", 1}, {"b", "x"}};
  EXPECT_EQ(error_of(doc, scene_schema), "scene.json: at /extras/b: got \"x\", expected a number");
  doc["extras"] = {{"a", 1}, {"b", 2.5}};
  EXPECT_NO_THROW(validate(doc, scene_schema, "scene.json"));
}

TEST(Config, EnumConstAndItems) {
  json doc = good_scene();
  doc["process"] = {{"output", {{"format", "vtk"}}}};
  EXPECT_EQ(
      error_of(doc, scene_schema),
      "scene.json: at /process/output/format: got \"vtk\", expected one of: \"xdmf\", \"csv\"");
  doc = good_scene();
  doc["version"] = 2;
  EXPECT_EQ(error_of(doc, scene_schema), "scene.json: at /version: got 2, expected the value 1");
  doc["version"] = 1.0;
  EXPECT_NO_THROW(validate(doc, scene_schema, "scene.json"));
  doc = good_scene();
  doc["tools"] = json::array();
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /tools: got 0 items, expected at least 1 items");
  doc["tools"] = json::array({good_scene()["tools"][0], good_scene()["tools"][0],
                              good_scene()["tools"][0], good_scene()["tools"][0]});
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /tools: got 4 items, expected at most 3 items");
}

TEST(Config, OneOfWithKindReportsTheMatchingBranch) {
  json doc = good_scene();
  doc["tools"][0]["radius_mm"] = -5;
  EXPECT_EQ(error_of(doc, scene_schema),
            "scene.json: at /tools/0/radius_mm: got -5, expected a number > 0");
  doc = good_scene();
  doc["tools"][1]["kind"] = "cylinder";
  EXPECT_EQ(
      error_of(doc, scene_schema),
      "scene.json: at /tools/1/kind: got \"cylinder\", expected one of: \"sphere\", \"plane\"");
  doc = good_scene();
  doc["tools"][1].erase("kind");
  EXPECT_NE(error_of(doc, scene_schema)
                .find("at /tools/1: got no \"kind\", expected a required key \"kind\""),
            std::string::npos);
}

TEST(Config, OneOfAndAnyOfWithoutKind) {
  const json schema = json::parse(R"({"type": "object", "properties": {
      "size": {"oneOf": [{"type": "number", "minimum": 0},
                         {"type": "array", "items": {"type": "number"}, "minItems": 2}]},
      "either": {"anyOf": [{"type": "integer"}, {"type": "number", "minimum": 0}]},
      "both": {"oneOf": [{"type": "integer"}, {"type": "number", "minimum": 0}]},
      "made": {"anyOf": [{"type": "object", "required": ["a"],
                          "properties": {"a": {"type": "number"}, "b": {"default": 3}}},
                         {"type": "string"}]}}})");
  EXPECT_NO_THROW(validate(json{{"size", 3}}, schema, "f.json"));
  EXPECT_NO_THROW(validate(json{{"size", {1, 2}}}, schema, "f.json"));
  // The deepest failure is the most specific one.
  EXPECT_EQ(error_of(json{{"size", {1, "x"}}}, schema),
            "scene.json: at /size/1: got \"x\", expected a number");
  // Equally deep failures are listed together.
  EXPECT_EQ(error_of(json{{"size", "x"}}, schema),
            "scene.json: at /size: got \"x\", expected a number; or an array");
  EXPECT_NO_THROW(validate(json{{"either", -2}}, schema, "f.json"));  // integer branch
  EXPECT_NO_THROW(validate(json{{"both", -2}}, schema, "f.json"));
  EXPECT_NE(error_of(json{{"both", 2}}, schema).find("matches 2"), std::string::npos);
  // Defaults from the branch that matched are kept.
  const json out = validate(json{{"made", {{"a", 1}}}}, schema, "f.json");
  EXPECT_EQ(out["made"]["b"], 3);
}

TEST(Config, SchemaBugsAreNotInputErrors) {
  const json typo = json::parse(R"({"type": "object", "properties": {"a": {"minimun": 0}}})");
  EXPECT_THROW(validate(json{{"a", 1}}, typo, "f.json"), std::logic_error);
  const json bad_ref = json::parse(R"({"properties": {"a": {"$ref": "#/definitions/none"}}})");
  EXPECT_THROW(validate(json{{"a", 1}}, bad_ref, "f.json"), std::logic_error);
}

TEST(Config, LoadValidatedReportsParseErrorsWithLineAndColumn) {
  const auto dir = std::filesystem::temp_directory_path() / "wovenform_test_config";
  std::filesystem::create_directories(dir);
  const std::string schema_path = (dir / "schema.json").string();
  const std::string doc_path = (dir / "scene.json").string();
  std::ofstream(schema_path) << scene_schema.dump(2);
  std::ofstream(doc_path) << "{\n  \"blank\": {\"width_mm\": 1,\n   \"length_mm\": }\n}\n";
  try {
    load_validated(doc_path, schema_path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(doc_path + ": line 3, column ", 0), 0u) << msg;
    EXPECT_NE(msg.find("syntax error"), std::string::npos) << msg;
  }
  // Duplicate keys are an error at their pointer (arrays counted correctly).
  std::ofstream(doc_path) << R"({"tools": [{"kind": "plane"}, {"kind": "sphere", "radius_mm": 1,
                                 "radius_mm": 2}], "blank": {}})";
  try {
    load_validated(doc_path, schema_path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), doc_path +
                                         ": at /tools/1/radius_mm: got \"radius_mm\" a second "
                                         "time, expected each key once per object");
  }
  std::ofstream(doc_path) << good_scene().dump();
  const json out = load_validated(doc_path, schema_path);
  EXPECT_EQ(out["blank"]["elements"], 20);
  EXPECT_THROW(load_validated((dir / "missing.json").string(), schema_path), InputError);
  try {
    load_validated((dir / "missing.json").string(), schema_path);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.json"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(Config, DataDirFollowsEnvironment) {
  unsetenv("WOVENFORM_DATA_DIR");
  EXPECT_EQ(data_dir(), std::string(WOVENFORM_SOURCE_DIR) + "/data");
  EXPECT_EQ(schema_dir(), std::string(WOVENFORM_SOURCE_DIR) + "/data/schemas");
  setenv("WOVENFORM_DATA_DIR", "/tmp/wf_data", 1);
  EXPECT_EQ(data_dir(), "/tmp/wf_data");
  EXPECT_EQ(schema_dir(), "/tmp/wf_data/schemas");
  unsetenv("WOVENFORM_DATA_DIR");
}
