// The small XML reader of objects_xml.hpp.
#include "sim/objects_xml.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace smoothbeta::sim::internal {
namespace {

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }
bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == ':' ||
         c == '.';
}

class Parser {
 public:
  explicit Parser(const std::string& text) : text_(text) {}

  std::vector<XmlElement> run() {
    std::vector<int> open;
    while (true) {
      pos_ = text_.find('<', pos_);
      if (pos_ == std::string::npos) break;
      if (starts("<!--")) {
        skip_past("-->", "comment");
      } else if (starts("<?")) {
        skip_past("?>", "processing instruction");
      } else if (starts("<![CDATA[")) {
        skip_past("]]>", "CDATA section");
      } else if (starts("<!")) {
        skip_past(">", "declaration");
      } else if (starts("</")) {
        const std::size_t at = pos_;
        pos_ += 2;
        const std::string tag = name();
        skip_spaces();
        expect('>');
        if (open.empty() || elements_[open.back()].tag != tag)
          fail(at, "</" + tag + "> does not close " +
                       (open.empty() ? std::string("any element")
                                     : "<" + elements_[open.back()].tag + ">"));
        elements_[open.back()].content_end = at;
        elements_[open.back()].end = pos_;
        open.pop_back();
      } else {
        const int index = start_tag(open.empty() ? -1 : open.back());
        if (elements_[index].end == 0) open.push_back(index);
      }
    }
    if (!open.empty())
      fail(elements_[open.back()].begin, "<" + elements_[open.back()].tag + "> is never closed");
    if (elements_.empty()) fail(0, "no XML element");
    return std::move(elements_);
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    throw std::runtime_error("line " + std::to_string(line_of(text_, at)) + ": " + what);
  }
  bool starts(const char* s) const {
    return text_.compare(pos_, std::char_traits<char>::length(s), s) == 0;
  }
  void skip_past(const char* end, const char* what) {
    const std::size_t found = text_.find(end, pos_);
    if (found == std::string::npos) fail(pos_, std::string("unterminated ") + what);
    pos_ = found + std::char_traits<char>::length(end);
  }
  void skip_spaces() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }
  void expect(char c) {
    if (pos_ >= text_.size() || text_[pos_] != c) fail(pos_, std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string name() {
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && is_name_char(text_[pos_])) ++pos_;
    if (pos_ == begin) fail(begin, "expected a name");
    return text_.substr(begin, pos_ - begin);
  }

  int start_tag(int parent) {
    XmlElement e;
    e.begin = pos_++;
    e.tag = name();
    e.name_end = pos_;
    e.parent = parent;
    while (true) {
      skip_spaces();
      if (pos_ >= text_.size()) fail(e.begin, "unterminated <" + e.tag + ">");
      if (text_[pos_] == '/') {
        ++pos_;
        expect('>');
        e.content_begin = e.content_end = e.end = pos_;
        break;
      }
      if (text_[pos_] == '>') {
        e.content_begin = ++pos_;
        break;
      }
      XmlAttribute a;
      a.begin = pos_;
      a.name = name();
      skip_spaces();
      expect('=');
      skip_spaces();
      if (pos_ >= text_.size() || (text_[pos_] != '"' && text_[pos_] != '\''))
        fail(pos_, "attribute " + a.name + ": expected a quoted value");
      const char quote = text_[pos_++];
      const std::size_t close = text_.find(quote, pos_);
      if (close == std::string::npos) fail(pos_, "attribute " + a.name + ": unterminated value");
      a.value_begin = pos_;
      a.value_end = close;
      a.value = text_.substr(pos_, close - pos_);
      pos_ = close + 1;
      e.attributes.push_back(std::move(a));
    }
    elements_.push_back(std::move(e));
    const int index = static_cast<int>(elements_.size()) - 1;
    if (parent >= 0)
      elements_[parent].children.push_back(index);
    else if (index != 0)
      fail(elements_[index].begin, "more than one root element");
    return index;
  }

  const std::string& text_;
  std::size_t pos_ = 0;
  std::vector<XmlElement> elements_;
};

}  // namespace

const XmlAttribute* XmlElement::attribute(const std::string& name) const {
  for (const auto& a : attributes)
    if (a.name == name) return &a;
  return nullptr;
}

std::vector<XmlElement> parse_xml(const std::string& text) { return Parser(text).run(); }

std::size_t line_of(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + offset, '\n'));
}

}  // namespace smoothbeta::sim::internal
