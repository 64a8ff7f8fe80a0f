#include "estimation/io/plain_yaml.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

#include "estimation/io/input_guard.h"

namespace activecal::yaml {

std::optional<uint32_t> PlainTree::Find(uint32_t map, const char* key) const {
  const std::string_view name(key);
  for (size_t i = 0; i + 1 < at(map).size; i += 2) {
    const uint32_t k = Child(map, i);
    if (at(k).kind == PlainNode::Kind::kScalar && Scalar(k) == name) return Child(map, i + 1);
  }
  return std::nullopt;
}

namespace {

// Keys beyond this many in one mapping are left to yaml-cpp (the duplicate
// check here compares each key with the ones before it).
constexpr size_t kMaxPlainKeys = 512;

// yaml-cpp refuses an implicit key whose ':' is more than 1024 characters
// from its start; longer ones are left to it.
constexpr size_t kMaxKeyChars = 1000;

bool NameStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
bool NameChar(char c) { return NameStart(c) || c == '.' || c == '-'; }
bool FlowPlainChar(char c) { return NameStart(c) || c == '.' || c == '-' || c == '+' || c == '~' || c == '/'; }
bool IsNullText(std::string_view s) { return s == "~" || s == "null" || s == "Null" || s == "NULL"; }

// The subset's grammar (plain_yaml.h). Every function either consumes what
// it reads or throws Decline; positions are byte offsets into the text.
class Parser {
 public:
  struct Decline {};

  explicit Parser(std::string text) : n_(text.size()) { tree_.text = std::move(text); }

  PlainTree Run() {
    // One node for about every separator: the tree is allocated once.
    size_t separators = 1;
    for (char c : t_) {
      if (!(c == '\n' || (c >= 0x20 && c <= 0x7e))) No();
      separators += c == ',' || c == ':' || c == '\n' || c == '[' || c == '{';
    }
    // Offsets are 32-bit (the input guard's limit is far below).
    if (n_ > std::numeric_limits<uint32_t>::max() / 2) No();
    tree_.nodes.reserve(std::min(separators, limits::kMaxYamlNodes));
    tree_.children.reserve(std::min(separators, limits::kMaxYamlNodes));
    const size_t line = ContentLine(0);
    if (line == n_) No();  // only comments: yaml-cpp's null document
    const int ind = IndentAt(line);
    const size_t c = line + static_cast<size_t>(ind);
    if (t_[c] == '[' || t_[c] == '{') {
      // A document that is one flow collection (JSON) may span lines.
      size_t i = c;
      Flow(&i, /*multiline=*/true);
      RestOfLine(i, i);
    } else {
      BlockNodeAt(line, ind);
    }
    if (ContentLine(pos_) != n_) No();
    if (n_ + decoded_.size() > std::numeric_limits<uint32_t>::max() / 2) No();
    for (uint32_t i : decoded_nodes_) tree_.nodes[i].begin += static_cast<uint32_t>(n_);
    tree_.text += decoded_;
    return std::move(tree_);
  }

 private:
  [[noreturn]] static void No() { throw Decline{}; }

  char At(size_t i) const { return i < n_ ? t_[i] : '\0'; }

  uint32_t New(PlainNode::Kind kind) {
    if (tree_.nodes.size() >= limits::kMaxYamlNodes) No();
    tree_.nodes.emplace_back();
    tree_.nodes.back().kind = kind;
    return static_cast<uint32_t>(tree_.nodes.size() - 1);
  }

  // A scalar that is the document's bytes [begin, begin + size).
  uint32_t NewScalar(size_t begin, size_t size, bool quoted) {
    if (!quoted && IsNullText(std::string_view(t_).substr(begin, size))) return New(PlainNode::Kind::kNull);
    const uint32_t i = New(PlainNode::Kind::kScalar);
    tree_.nodes[i].begin = static_cast<uint32_t>(begin);
    tree_.nodes[i].size = static_cast<uint32_t>(size);
    tree_.nodes[i].quoted = quoted;
    return i;
  }
  // A quoted scalar whose escapes changed its bytes: kept after the
  // document (in decoded_ until the parse ends, so that the document's
  // text never changes under the parse).
  uint32_t NewDecoded(const std::string& decoded) {
    const uint32_t i = New(PlainNode::Kind::kScalar);
    tree_.nodes[i].begin = static_cast<uint32_t>(decoded_.size());
    tree_.nodes[i].size = static_cast<uint32_t>(decoded.size());
    tree_.nodes[i].quoted = true;
    tree_.nodes[i].decoded = true;
    decoded_ += decoded;
    decoded_nodes_.push_back(i);
    return i;
  }

  // A scalar's text during the parse (a decoded one's is still in decoded_).
  std::string_view Text(uint32_t i) const {
    const PlainNode& n = tree_.nodes[i];
    return std::string_view(n.decoded ? decoded_ : t_).substr(n.begin, n.size);
  }

  // A collection's children are gathered on pending_ as they are read (its
  // nested collections have moved theirs out by then) and moved into
  // tree_.children, one contiguous range, when it closes.
  size_t Open() const { return pending_.size(); }
  void Close(uint32_t node, size_t mark) {
    tree_.nodes[node].begin = static_cast<uint32_t>(tree_.children.size());
    tree_.nodes[node].size = static_cast<uint32_t>(pending_.size() - mark);
    tree_.children.insert(tree_.children.end(), pending_.begin() + static_cast<std::ptrdiff_t>(mark), pending_.end());
    pending_.resize(mark);
  }

  void Enter() {
    if (++depth_ > kMaxPlainDepth) No();
  }
  void Leave() { --depth_; }

  // A mapping's next key (its keys so far: pending_ from `mark`, every
  // other one): refused where given before.
  void AddKey(size_t mark, uint32_t key) {
    if (tree_.nodes[key].kind != PlainNode::Kind::kScalar) No();
    if ((pending_.size() - mark) / 2 >= kMaxPlainKeys) No();
    const std::string_view name = Text(key);
    for (size_t i = mark; i < pending_.size(); i += 2) {
      if (Text(pending_[i]) == name) No();
    }
    pending_.push_back(key);
  }

  // --- Lines.
  size_t EndOf(size_t p) const {
    const size_t e = t_.find('\n', p);
    return e == std::string::npos ? n_ : e;
  }
  size_t NextLine(size_t p) const {
    const size_t e = EndOf(p);
    return e == n_ ? n_ : e + 1;
  }
  int IndentAt(size_t line) const {
    size_t i = line;
    while (i < n_ && t_[i] == ' ') ++i;
    return static_cast<int>(i - line);
  }
  // From a line's start, the first line with content (not blank, not only
  // a comment); n_ at the end. Directives and document markers decline.
  size_t ContentLine(size_t line) const {
    while (line < n_) {
      size_t i = line;
      while (i < n_ && t_[i] == ' ') ++i;
      if (i < n_ && t_[i] != '\n' && t_[i] != '#') {
        if (i == line && (t_[i] == '%' || t_.compare(i, 3, "---") == 0 || t_.compare(i, 3, "...") == 0)) No();
        return line;
      }
      line = NextLine(line);
    }
    return n_;
  }
  bool IsDash(size_t i) const { return At(i) == '-' && (At(i + 1) == ' ' || At(i + 1) == '\n' || i + 1 == n_); }
  // A name followed by ':' and a space or the line's end.
  bool KeyAt(size_t i) const {
    if (!NameStart(At(i))) return false;
    size_t e = i;
    while (NameChar(At(e))) ++e;
    return At(e) == ':' && (At(e + 1) == ' ' || At(e + 1) == '\n' || e + 1 == n_);
  }
  // After a value ending at `end` (`from` is where to look): spaces, then
  // the line's end or a comment after a space. Moves to the next line.
  void RestOfLine(size_t from, size_t end) {
    size_t r = from;
    while (At(r) == ' ') ++r;
    if (r < n_ && t_[r] != '\n' && (t_[r] != '#' || r == end)) No();
    pos_ = NextLine(r);
  }

  // --- Block context.

  // The node that starts the content line `line` (indent `ind`).
  uint32_t BlockNodeAt(size_t line, int ind) {
    const size_t c = line + static_cast<size_t>(ind);
    if (IsDash(c)) return BlockSequence(line, ind);
    if (KeyAt(c)) return BlockMap(c, ind);
    No();
  }

  // A value given on the lines after its key or dash (pos_ at the next
  // line): a node indented more than `parent`, a list at `parent` itself
  // where `compact` (a mapping's value), else null.
  uint32_t BlockBelow(int parent, bool compact) {
    const size_t line = ContentLine(pos_);
    pos_ = line;
    if (line == n_) return New(PlainNode::Kind::kNull);
    const int ind = IndentAt(line);
    if (ind > parent || (compact && ind == parent && IsDash(line + static_cast<size_t>(ind)))) {
      return BlockNodeAt(line, ind);
    }
    return New(PlainNode::Kind::kNull);
  }

  // A value on its key's or dash's line, from `v`; its parent collection's
  // column is `parent` (a line indented more after it would continue it).
  uint32_t InlineValue(size_t v, int parent) {
    const char c = t_[v];
    uint32_t node = 0;
    size_t end = v;
    if (c == '[' || c == '{') {
      node = Flow(&end, /*multiline=*/false);
    } else if (c == '"' || c == '\'') {
      node = Quoted(&end);
    } else {
      node = BlockPlain(v, &end);
    }
    RestOfLine(end, end);
    const size_t next = ContentLine(pos_);
    if (next < n_ && IndentAt(next) > parent) No();
    return node;
  }

  // A plain scalar in block context, from `v` to the line's end or " #".
  uint32_t BlockPlain(size_t v, size_t* end) {
    const char c = t_[v];
    if (std::strchr("-?:,[]{}#&*!|>'\"%@`", c) != nullptr) {
      // Only '-' may start one here (a negative number), never "- ".
      if (!(c == '-' && At(v + 1) != ' ' && At(v + 1) != '\n' && v + 1 < n_)) No();
    }
    const size_t eol = EndOf(v);
    size_t e = v;
    for (; e < eol; ++e) {
      const char x = t_[e];
      if (x == ' ' && At(e + 1) == '#') break;
      if (x == ':' && (e + 1 == eol || t_[e + 1] == ' ')) No();
      if (x == '[' || x == ']' || x == '{' || x == '}' || x == ',') No();
    }
    while (e > v && t_[e - 1] == ' ') --e;
    *end = e;
    return NewScalar(v, e - v, false);
  }

  uint32_t BlockMap(size_t key_pos, int col) {
    Enter();
    const uint32_t map = New(PlainNode::Kind::kMap);
    const size_t mark = Open();
    size_t k = key_pos;
    while (true) {
      if (!KeyAt(k)) No();
      size_t e = k;
      while (NameChar(At(e))) ++e;
      if (IsNullText(std::string_view(t_).substr(k, e - k))) No();
      if (e - k > kMaxKeyChars) No();
      AddKey(mark, NewScalar(k, e - k, false));
      size_t v = e + 1;
      while (At(v) == ' ') ++v;
      uint32_t value = 0;
      if (v >= n_ || t_[v] == '\n' || t_[v] == '#') {
        pos_ = NextLine(v);
        value = BlockBelow(col, /*compact=*/true);
      } else {
        value = InlineValue(v, col);
      }
      pending_.push_back(value);
      const size_t line = ContentLine(pos_);
      pos_ = line;
      if (line == n_) break;
      const int ind = IndentAt(line);
      if (ind < col) break;
      if (ind > col || IsDash(line + static_cast<size_t>(ind))) No();
      k = line + static_cast<size_t>(ind);
    }
    Close(map, mark);
    Leave();
    return map;
  }

  uint32_t BlockSequence(size_t line, int s) {
    Enter();
    const uint32_t seq = New(PlainNode::Kind::kSequence);
    const size_t mark = Open();
    size_t l = line;
    while (true) {
      const size_t dash = l + static_cast<size_t>(s);
      size_t v = dash + 1;
      while (At(v) == ' ') ++v;
      uint32_t item = 0;
      if (v >= n_ || t_[v] == '\n' || t_[v] == '#') {
        pos_ = NextLine(v);
        item = BlockBelow(s, /*compact=*/false);
      } else if (IsDash(v)) {
        No();  // "- - x"
      } else if (KeyAt(v)) {
        item = BlockMap(v, static_cast<int>(v - l));
      } else {
        item = InlineValue(v, s);
      }
      pending_.push_back(item);
      const size_t next = ContentLine(pos_);
      pos_ = next;
      if (next == n_) break;
      const int ind = IndentAt(next);
      if (ind < s) break;
      if (ind > s) No();
      // The same indent but no dash: the enclosing mapping's next key.
      if (!IsDash(next + static_cast<size_t>(s))) break;
      l = next;
    }
    Close(seq, mark);
    Leave();
    return seq;
  }

  // --- Scalars and flow context.

  // A quoted scalar at *i, on one line; *i moves past its closing quote.
  uint32_t Quoted(size_t* i) {
    const char q = t_[*i];
    std::string out;
    bool changed = false;  // an escape or '' resolved: out differs from the bytes
    size_t p = *i + 1;
    while (true) {
      const char c = At(p);
      if (p >= n_ || c == '\n') No();
      if (c == q) {
        if (q == '\'' && At(p + 1) == '\'') {
          out += '\'';
          changed = true;
          p += 2;
          continue;
        }
        break;
      }
      if (q == '"' && c == '\\') {
        const char e = At(p + 1);
        switch (e) {
          case '"': out += '"'; break;
          case '\\': out += '\\'; break;
          case '/': out += '/'; break;
          case 'b': out += '\b'; break;
          case 'f': out += '\f'; break;
          case 'n': out += '\n'; break;
          case 'r': out += '\r'; break;
          case 't': out += '\t'; break;
          default: No();
        }
        changed = true;
        p += 2;
        continue;
      }
      out += c;
      ++p;
    }
    const size_t begin = *i + 1;
    *i = p + 1;
    return changed ? NewDecoded(out) : NewScalar(begin, p - begin, true);
  }

  // Spaces (and, where `multiline`, newlines) in flow context.
  void Space(size_t* i, bool multiline) const {
    while (*i < n_) {
      const char c = t_[*i];
      if (c == ' ') {
        ++*i;
      } else if (c == '\n') {
        if (!multiline) No();
        ++*i;
        // A document marker at a line's start ends a flow collection for
        // yaml-cpp ("end of flow not found").
        if (t_.compare(*i, 3, "---") == 0 || t_.compare(*i, 3, "...") == 0) No();
      } else if (c == '#') {
        No();  // comments inside a flow collection are left to yaml-cpp
      } else {
        break;
      }
    }
  }

  uint32_t FlowPlain(size_t* i) {
    size_t e = *i;
    while (FlowPlainChar(At(e))) ++e;
    if (e == *i) No();
    const char next = At(e);
    if (!(next == ' ' || next == '\n' || next == ',' || next == ']' || next == '}' || next == ':')) No();
    if (e - *i == 1 && t_[*i] == '-') No();
    const size_t begin = *i;
    *i = e;
    return NewScalar(begin, e - begin, false);
  }

  uint32_t FlowValue(size_t* i, bool multiline) {
    const char c = At(*i);
    if (c == '[' || c == '{') return Flow(i, multiline);
    if (c == '"' || c == '\'') return Quoted(i);
    return FlowPlain(i);
  }

  // A flow collection at *i; *i moves past its closing bracket.
  uint32_t Flow(size_t* i, bool multiline) {
    Enter();
    const bool map = t_[*i] == '{';
    const char close = map ? '}' : ']';
    const uint32_t node = New(map ? PlainNode::Kind::kMap : PlainNode::Kind::kSequence);
    tree_.nodes[node].flow = true;
    const size_t mark = Open();
    size_t p = *i + 1;
    Space(&p, multiline);
    if (At(p) == close) {
      ++p;
    } else {
      while (true) {
        if (map) {
          const bool quoted_key = At(p) == '"' || At(p) == '\'';
          const size_t key_start = p;
          const uint32_t key = quoted_key ? Quoted(&p) : FlowPlain(&p);
          AddKey(mark, key);
          Space(&p, /*multiline=*/false);  // an implicit key and its ':' share a line
          if (At(p) != ':' || p - key_start > kMaxKeyChars) No();
          ++p;
          if (!quoted_key && !(At(p) == ' ' || At(p) == '\n')) No();
          Space(&p, multiline);
          if (At(p) == ',' || At(p) == '}') No();  // an empty value
        }
        const uint32_t value = FlowValue(&p, multiline);
        pending_.push_back(value);
        Space(&p, multiline);
        if (At(p) == ',') {
          ++p;
          Space(&p, multiline);
          if (At(p) == close) No();  // a trailing comma
          continue;
        }
        if (At(p) == close) {
          ++p;
          break;
        }
        No();
      }
    }
    *i = p;
    Close(node, mark);
    Leave();
    return node;
  }

  PlainTree tree_;                      // declared first: t_ refers to its text
  const std::string& t_ = tree_.text;  // the document, unchanged until Run returns
  const size_t n_;
  std::vector<uint32_t> pending_;
  std::string decoded_;                 // quoted scalars with escapes resolved
  std::vector<uint32_t> decoded_nodes_;  // their nodes (begin: into decoded_)
  size_t pos_ = 0;  // block context: the start of the line to read next
  int depth_ = 0;
};

}  // namespace

std::optional<PlainTree> ParsePlain(std::string text) {
  try {
    return Parser(std::move(text)).Run();
  } catch (const Parser::Decline&) {
    return std::nullopt;
  }
}

YAML::Node ToYamlCpp(const PlainTree& tree, uint32_t index) {
  const PlainNode& n = tree.at(index);
  switch (n.kind) {
    case PlainNode::Kind::kNull:
      return YAML::Node(YAML::NodeType::Null);
    case PlainNode::Kind::kScalar: {
      YAML::Node s(std::string(tree.Scalar(index)));
      s.SetTag(n.quoted ? "!" : "?");
      return s;
    }
    case PlainNode::Kind::kSequence: {
      YAML::Node s(YAML::NodeType::Sequence);
      s.SetTag("?");
      s.SetStyle(n.flow ? YAML::EmitterStyle::Flow : YAML::EmitterStyle::Block);
      for (size_t k = 0; k < n.size; ++k) s.push_back(ToYamlCpp(tree, tree.Child(index, k)));
      return s;
    }
    case PlainNode::Kind::kMap: {
      YAML::Node m(YAML::NodeType::Map);
      m.SetTag("?");
      m.SetStyle(n.flow ? YAML::EmitterStyle::Flow : YAML::EmitterStyle::Block);
      for (size_t k = 0; k + 1 < n.size; k += 2) {
        m.force_insert(ToYamlCpp(tree, tree.Child(index, k)), ToYamlCpp(tree, tree.Child(index, k + 1)));
      }
      return m;
    }
  }
  return YAML::Node();
}

}  // namespace activecal::yaml
