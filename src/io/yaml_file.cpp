#include "omniloc/io/yaml_file.hpp"

#include <yaml-cpp/eventhandler.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "omniloc/io/input_error.hpp"
#include "omniloc/io/printable_text.hpp"

namespace omniloc::io {

namespace {

/// Walks a document's parse events (each node once, aliases not followed, so also a document
/// whose aliases nest exponentially) and throws InputError at the first key or value that
/// loadYamlFile refuses, naming its key.
class TextCheck : public YAML::EventHandler {
 public:
  explicit TextCheck(const std::string& path) : path_(path) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}

  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    if (atKey()) {
      fail(mark, keyPlace(), "a key must be a name, not empty or null");
    }
    remember(anchor, std::nullopt);
    done();
  }

  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    if (atKey()) {
      const auto found = anchored_.find(anchor);
      if (found == anchored_.end() || !found->second) {
        fail(mark, keyPlace(), "a key must be a name, not an alias of a list, mapping or null");
      }
      key(mark, *found->second);
    }
    done();
  }

  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                const std::string& value) override {
    checkTag(mark, tag);
    if (atKey()) {
      key(mark, value, tag);
    } else {
      requireText(mark, valuePath(), "value", value);
    }
    remember(anchor, value);
    done();
  }

  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    start(mark, tag, anchor, false);
  }
  void OnSequenceEnd() override { end(); }

  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    start(mark, tag, anchor, true);
  }
  void OnMapEnd() override { end(); }

 private:
  /// An open list or mapping: its path, and where in it the next node goes.
  struct Level {
    bool map = false;
    std::string path;
    bool at_key = true;    ///< a mapping's next node is a key
    std::string key;       ///< the key of the value that comes next
    std::size_t next = 0;  ///< a list's next index
  };

  bool atKey() const { return !levels_.empty() && levels_.back().map && levels_.back().at_key; }

  std::string parentPath() const { return levels_.empty() ? std::string() : levels_.back().path; }

  /// The mapping a key that is no name is in, for its message.
  std::string keyPlace() const { return parentPath().empty() ? "(root)" : parentPath(); }

  static std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

  /// The path of the node that comes next, as a value (a mapping's value or a list's entry).
  std::string valuePath() const {
    if (levels_.empty()) {
      return "(root)";
    }
    const Level& level = levels_.back();
    return level.map ? join(level.path, level.key)
                     : level.path + "[" + std::to_string(level.next) + "]";
  }

  [[noreturn]] void fail(const YAML::Mark& mark, const std::string& key,
                         const std::string& what) const {
    throw InputError(path_, mark.line + 1, mark.column + 1, key, what);
  }

  void requireText(const YAML::Mark& mark, const std::string& key, const char* part,
                   const std::string& text) const {
    if (const std::optional<Unprintable> bad = firstUnprintable(text, true)) {
      fail(mark, key,
           std::string(part) + " '" + printable(text) + "' holds " + bad->what + " (" +
               printable(std::string_view(text).substr(bad->offset, bad->length)) + " at byte " +
               std::to_string(bad->offset + 1) +
               "): YAML takes UTF-8 text without control characters but tab and line feed");
    }
  }

  void checkTag(const YAML::Mark& mark, const std::string& tag) const {
    requireText(mark, atKey() ? parentPath() : valuePath(), "tag", tag);
  }

  /// A key: text, and short enough to write back (with its tag) as an implicit key.
  void key(const YAML::Mark& mark, const std::string& text, const std::string& tag = "") {
    const std::string path = join(parentPath(), text);
    requireText(mark, path, "key", text);
    const std::size_t bytes = text.size() + (tag == "?" || tag == "!" ? 0 : tag.size());
    if (bytes > kMaxYamlKeyBytes) {
      fail(mark, path,
           "a key of " + std::to_string(bytes) + " bytes; keys are at most " +
               std::to_string(kMaxYamlKeyBytes));
    }
    levels_.back().key = text;
  }

  void remember(YAML::anchor_t anchor, std::optional<std::string> scalar) {
    if (anchor != YAML::NullAnchor) {
      anchored_[anchor] = std::move(scalar);
    }
  }

  void start(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t anchor, bool map) {
    if (atKey()) {
      fail(mark, keyPlace(), "a key must be a name, not a list or mapping");
    }
    checkTag(mark, tag);
    remember(anchor, std::nullopt);
    levels_.push_back({map, levels_.empty() ? std::string() : valuePath(), true, {}, 0});
  }

  void end() {
    levels_.pop_back();
    done();
  }

  /// A node is complete: the next goes after it.
  void done() {
    if (levels_.empty()) {
      return;
    }
    Level& level = levels_.back();
    if (level.map) {
      level.at_key = !level.at_key;
    } else {
      ++level.next;
    }
  }

  const std::string& path_;
  std::vector<Level> levels_;
  /// What each anchor names: a scalar's text, or nullopt (a list, mapping or null).
  std::unordered_map<YAML::anchor_t, std::optional<std::string>> anchored_;
};

/// The file's bytes; InputError when it cannot be read or is too large.
std::string readYamlText(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw InputError(path, 0, 0, "", "is a directory, expected a YAML file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path, 0, 0, "", "cannot be read");
  }
  std::string text;
  char buffer[64 * 1024];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxYamlFileBytes) {
      throw InputError(path, 0, 0, "",
                       "larger than " + std::to_string(kMaxYamlFileBytes >> 20) + " MiB");
    }
  }
  if (in.bad()) {
    throw InputError(path, 0, 0, "", "cannot be read");
  }
  return text;
}

/// A mapping or list holds a node past the file's first byte (a copy's nodes are all at it).
bool loadedFromFile(const YAML::Node& map) {
  if (!map || map.Mark().line < 0) {
    return false;
  }
  if (map.Mark().pos > 0) {
    return true;
  }
  const auto past = [](const YAML::Node& node) { return node && node.Mark().pos > 0; };
  if (map.IsMap()) {
    for (const auto& entry : map) {
      if (past(entry.first) || past(entry.second)) {
        return true;
      }
    }
  } else if (map.IsSequence()) {
    for (const YAML::Node& entry : map) {
      if (past(entry)) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace

YAML::Node loadYamlFile(const std::string& path) {
  // The non-throwing exists: a path from a file (tracker.calibration) may be too long to stat.
  std::error_code error;
  if (!std::filesystem::exists(path, error)) {
    throw InputError(path, 0, 0, "", error ? "cannot be read: " + error.message() : "no such file");
  }
  const std::string text = readYamlText(path);
  try {
    {
      std::istringstream in(text);
      YAML::Parser parser(in);
      TextCheck check(path);
      parser.HandleNextDocument(check);
    }
    YAML::Node node = YAML::Load(text);
    return node.IsNull() ? YAML::Node(YAML::NodeType::Map) : node;
  } catch (const YAML::ParserException& e) {
    throw InputError(path, e.mark.line + 1, e.mark.column + 1, "", e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(path, 0, 0, "", e.what());
  }
}

int yamlLine(const YAML::Node& map, const YAML::Node& node) {
  if (!node || node.Mark().line < 0 || !loadedFromFile(map)) {
    return 0;
  }
  return node.Mark().line + 1;
}

int yamlKeyLine(const YAML::Node& map, const std::string& key) {
  if (map && map.IsMap()) {
    for (const auto& entry : map) {
      if (entry.first.IsScalar() && entry.first.Scalar() == key) {
        return yamlLine(map, entry.first);
      }
    }
  }
  return yamlLine(map, map);
}

}  // namespace omniloc::io
