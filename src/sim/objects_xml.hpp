// Private to the object library: a small XML reader for users' MJCF files, and the cut. MuJoCo
// compiles the document but does not hand back its text, and an object must be cut out of the
// user's file (its assets and one body) and spliced into the world's document, so we need the
// elements with their positions in the source. Only what MJCF uses: elements, attributes, comments,
// processing instructions; no entities are decoded (names with '&' are not supported).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "smoothbeta/sim/mjcf.hpp"

namespace smoothbeta::sim::internal {

struct XmlAttribute {
  std::string name, value;
  std::size_t begin = 0;                       // offset of the name
  std::size_t value_begin = 0, value_end = 0;  // offsets of the value (inside the quotes)
};

struct XmlElement {
  std::string tag;
  std::vector<XmlAttribute> attributes;
  std::size_t begin = 0;          // the '<' of the start tag
  std::size_t name_end = 0;       // just after the tag name (where attributes can be added)
  std::size_t content_begin = 0;  // just after the start tag
  std::size_t content_end = 0;    // the '<' of the end tag (content_begin if self-closing)
  std::size_t end = 0;            // just after the element
  int parent = -1;
  std::vector<int> children;

  const XmlAttribute* attribute(const std::string& name) const;
};

// Elements in document order; element 0 is the root. Throws std::runtime_error with the line
// ("line N: ...") on malformed input.
std::vector<XmlElement> parse_xml(const std::string& text);

// 1-based line of an offset, for error messages.
std::size_t line_of(const std::string& text, std::size_t offset);

// What load_object_file takes from a user's file (objects_file_cut.cpp): the parts, with every
// referenced file read into memory and renamed object_file<i>_<name>, geoms named.
struct CutObject {
  MjcfParts parts;
  std::vector<std::string> geoms, notes;
  std::string description;
  std::string body_before_pos, body_after_pos;  // the body's text around its pos attribute
  std::string pos = "0 0 0";                    // the file's pos of the body

  std::string body_with_pos(const std::string& pos) const {
    return "    " + body_before_pos + " pos=\"" + pos + "\"" + body_after_pos + "\n";
  }
};
// Throws smoothbeta::FileError (path, line) for anything missing or against the conventions.
CutObject cut_object(const std::string& path);

}  // namespace smoothbeta::sim::internal
