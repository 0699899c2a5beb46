#include "gltf_compare.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "errors.h"
#include "gltf_accessor.h"

namespace shellmorph {
namespace {

// ---------------------------------------------------------------------------
// A small JSON reader: the comparison needs the document's own members and
// number texts, which tinygltf's model does not keep.

struct Json {
  enum class Kind { kNull, kBoolean, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  double number = 0;
  bool integer = false;  //!< a number written without fraction or exponent
  std::string text;      //!< a string's value, or a number as written
  std::vector<Json> elements;
  std::map<std::string, Json> members;
};

class JsonReader {
 public:
  JsonReader(const std::string& name, const std::string& text) : name_(name), text_(text) {}

  Json document() {
    Json value = read_value(0);
    skip_space();
    if (at_ < text_.size()) fail("text after the JSON value");
    return value;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    const long long line =
        1 + std::count(text_.begin(), text_.begin() + std::min(at_, text_.size()), '\n');
    throw InputError(name_ + ": JSON line " + std::to_string(line) + ": " + what +
                     " (expected glTF 2.0 JSON)");
  }

  void skip_space() {
    while (at_ < text_.size() &&
           (text_[at_] == ' ' || text_[at_] == '\t' || text_[at_] == '\n' || text_[at_] == '\r')) {
      ++at_;
    }
  }

  bool take(char c) {
    skip_space();
    if (at_ < text_.size() && text_[at_] == c) {
      ++at_;
      return true;
    }
    return false;
  }

  void expect(char c) {
    if (!take(c)) fail(std::string("missing '") + c + "'");
  }

  bool take_word(const char* word) {
    const std::size_t length = std::strlen(word);
    if (text_.compare(at_, length, word) != 0) return false;
    at_ += length;
    return true;
  }

  Json read_value(int depth) {
    if (depth > 200) fail("nesting deeper than 200");
    skip_space();
    if (at_ >= text_.size()) fail("unexpected end");
    Json value;
    const char c = text_[at_];
    if (c == '{') {
      value.kind = Json::Kind::kObject;
      ++at_;
      if (take('}')) return value;
      do {
        skip_space();
        if (at_ >= text_.size() || text_[at_] != '"') fail("missing member name");
        std::string key = read_string();
        expect(':');
        value.members[key] = read_value(depth + 1);
      } while (take(','));
      expect('}');
    } else if (c == '[') {
      value.kind = Json::Kind::kArray;
      ++at_;
      if (take(']')) return value;
      do {
        value.elements.push_back(read_value(depth + 1));
      } while (take(','));
      expect(']');
    } else if (c == '"') {
      value.kind = Json::Kind::kString;
      value.text = read_string();
    } else if (take_word("true") || take_word("false")) {
      value.kind = Json::Kind::kBoolean;
      value.boolean = c == 't';
    } else if (take_word("null")) {
      value.kind = Json::Kind::kNull;
    } else {
      read_number(value);
    }
    return value;
  }

  void read_number(Json& value) {
    const std::size_t begin = at_;
    while (at_ < text_.size() && std::strchr("+-0123456789.eE", text_[at_]) != nullptr) ++at_;
    value.kind = Json::Kind::kNumber;
    value.text = text_.substr(begin, at_ - begin);
    const char* first = text_.data() + begin;
    const auto result = std::from_chars(first, text_.data() + at_, value.number);
    if (value.text.empty() || result.ec != std::errc() || result.ptr != text_.data() + at_) {
      fail("'" + text_.substr(begin, std::max<std::size_t>(1, at_ - begin)) + "' is not a value");
    }
    value.integer = value.text.find_first_of(".eE") == std::string::npos;
  }

  void put_utf8(std::string& out, std::uint32_t code) {
    if (code < 0x80) {
      out += static_cast<char>(code);
    } else if (code < 0x800) {
      out += static_cast<char>(0xC0 | (code >> 6));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else if (code < 0x10000) {
      out += static_cast<char>(0xE0 | (code >> 12));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (code >> 18));
      out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    }
  }

  std::uint32_t read_hex4() {
    if (at_ + 4 > text_.size()) fail("short \\u escape");
    std::uint32_t code = 0;
    const auto result = std::from_chars(text_.data() + at_, text_.data() + at_ + 4, code, 16);
    if (result.ptr != text_.data() + at_ + 4) fail("bad \\u escape");
    at_ += 4;
    return code;
  }

  std::string read_string() {
    ++at_;  // the opening quote
    std::string out;
    while (true) {
      if (at_ >= text_.size()) fail("unterminated string");
      const char c = text_[at_++];
      if (c == '"') return out;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at_ >= text_.size()) fail("unterminated string");
      const char escape = text_[at_++];
      switch (escape) {
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          std::uint32_t code = read_hex4();
          if (code >= 0xD800 && code < 0xDC00 && text_.compare(at_, 2, "\\u") == 0) {
            at_ += 2;
            code = 0x10000 + ((code - 0xD800) << 10) + (read_hex4() - 0xDC00);
          }
          put_utf8(out, code);
          break;
        }
        default:
          out += escape;  // \" \\ \/
      }
    }
  }

  const std::string& name_;
  const std::string& text_;
  std::size_t at_ = 0;
};

// ---------------------------------------------------------------------------
// Files: the JSON text and the model (buffers decoded) of a .gltf or .glb.

std::uint32_t read_u32(const std::string& bytes, std::size_t at) {
  std::uint32_t value = 0;
  for (int b = 3; b >= 0; --b) value = (value << 8) | static_cast<unsigned char>(bytes[at + b]);
  return value;
}

bool keep_image_bytes(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  return true;
}

struct GltfFile {
  std::string path;
  Json json;
  tinygltf::Model model;
};

std::string json_of(const std::string& path, const std::string& bytes) {
  if (bytes.compare(0, 4, "glTF") != 0) return bytes;
  if (bytes.size() < 20 || read_u32(bytes, 4) != 2) {
    throw InputError(path + ": not a GLB version 2 file (expected a 12-byte header and chunks)");
  }
  const std::uint32_t length = read_u32(bytes, 12);
  if (read_u32(bytes, 16) != 0x4E4F534A || length > bytes.size() - 20) {
    throw InputError(path + ": the first GLB chunk is not a complete JSON chunk");
  }
  return bytes.substr(20, length);
}

GltfFile load_file(const std::string& path) {
  std::error_code error_code;
  if (std::filesystem::is_directory(path, error_code)) {
    throw InputError(path + ": cannot open (Is a directory)");
  }
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
  const std::string bytes{std::istreambuf_iterator<char>(stream), std::istreambuf_iterator<char>()};
  GltfFile file;
  file.path = path;
  file.json = JsonReader(path, json_of(path, bytes)).document();
  if (file.json.kind != Json::Kind::kObject) {
    throw InputError(path + ": the JSON is not an object (expected a glTF 2.0 document)");
  }
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_bytes, nullptr);
  std::string error, warning;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const bool loaded =
      bytes.compare(0, 4, "glTF") == 0
          ? loader.LoadBinaryFromMemory(&file.model, &error, &warning,
                                        reinterpret_cast<const unsigned char*>(bytes.data()),
                                        static_cast<unsigned int>(bytes.size()), dir)
          : loader.LoadASCIIFromString(&file.model, &error, &warning, bytes.data(),
                                       static_cast<unsigned int>(bytes.size()), dir);
  if (!loaded) {
    std::string reason = error.empty() ? warning : error;
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == '\r')) reason.pop_back();
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    throw InputError(path + ": cannot read glTF: " + (reason.empty() ? "malformed file" : reason));
  }
  return file;
}

// ---------------------------------------------------------------------------
// Comparison.

std::string shortest(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : value > 0 ? "inf" : "-inf";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string brief(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", value);
  return buffer;
}

//! The JSON members that only say how data is stored, not what it is.
bool is_storage(const std::vector<std::string>& path) {
  const std::size_t depth = path.size();
  if (depth == 1) return path[0] == "buffers" || path[0] == "bufferViews";
  if (depth == 2) return path[0] == "asset" && path[1] == "generator";
  if (depth != 3) return false;
  if (path[0] == "accessors") {
    return path[2] == "bufferView" || path[2] == "byteOffset" || path[2] == "sparse";
  }
  if (path[0] == "images") {
    return path[2] == "bufferView" || path[2] == "uri" || path[2] == "mimeType";
  }
  return false;
}

std::string pointer(const std::vector<std::string>& path) {
  std::string text;
  for (const std::string& part : path) text += "/" + part;
  return text.empty() ? "/" : text;
}

std::string describe(const Json& value) {
  switch (value.kind) {
    case Json::Kind::kNull:
      return "null";
    case Json::Kind::kBoolean:
      return value.boolean ? "true" : "false";
    case Json::Kind::kNumber:
      return value.text;
    case Json::Kind::kString:
      return "\"" + (value.text.size() > 60 ? value.text.substr(0, 57) + "..." : value.text) + "\"";
    case Json::Kind::kArray:
      return "an array of " + std::to_string(value.elements.size());
    default:
      return "an object";
  }
}

class Comparison {
 public:
  Comparison(const GltfFile& a, const GltfFile& b, const CompareOptions& options)
      : a_(a), b_(b), options_(options) {}

  CompareResult run() {
    std::vector<std::string> path;
    compare_json(a_.json, b_.json, path);
    compare_accessors();
    compare_images();
    return result_;
  }

 private:
  void report(long long& counter, const std::string& line) {
    ++counter;
    if (static_cast<int>(result_.differences.size()) < options_.max_reports) {
      result_.differences.push_back(line);
    }
  }

  //! The bound |x - y| must stay within, and whether it does.
  bool close(double x, double y, double& allowed) const {
    allowed =
        std::max(options_.tolerance * std::max(std::fabs(x), std::fabs(y)), options_.absolute);
    return x == y || std::fabs(x - y) <= allowed;  // NaN never matches
  }

  std::string numbers(double x, double y, double allowed) const {
    return shortest(x) + " vs " + shortest(y) + " (difference " + brief(std::fabs(x - y)) +
           ", allowed " + brief(allowed) + ")";
  }

  void compare_json(const Json& x, const Json& y, std::vector<std::string>& path) {
    if (is_storage(path)) return;
    const std::string where = located(path);
    if (x.kind != y.kind) {
      report(result_.json_differences, where + ": " + describe(x) + " vs " + describe(y));
      return;
    }
    switch (x.kind) {
      case Json::Kind::kNumber: {
        double allowed = 0;
        const bool exact = x.integer && y.integer;
        if (exact ? x.number != y.number : !close(x.number, y.number, allowed)) {
          report(result_.json_differences,
                 where + ": " +
                     (exact ? x.text + " vs " + y.text : numbers(x.number, y.number, allowed)));
        }
        return;
      }
      case Json::Kind::kArray: {
        if (x.elements.size() != y.elements.size()) {
          report(result_.json_differences, where + ": " + std::to_string(x.elements.size()) +
                                               " elements vs " + std::to_string(y.elements.size()));
        }
        const std::size_t common = std::min(x.elements.size(), y.elements.size());
        for (std::size_t i = 0; i < common; ++i) {
          path.push_back(std::to_string(i));
          compare_json(x.elements[i], y.elements[i], path);
          path.pop_back();
        }
        return;
      }
      case Json::Kind::kObject: {
        auto i = x.members.begin();
        auto j = y.members.begin();
        while (i != x.members.end() || j != y.members.end()) {
          const bool only_x = j == y.members.end() || (i != x.members.end() && i->first < j->first);
          const bool only_y = !only_x && (i == x.members.end() || j->first < i->first);
          const std::string& key = only_x ? i->first : j->first;
          path.push_back(key);
          if (only_x || only_y) {
            if (!is_storage(path)) {
              report(result_.json_differences, located(path) + ": only in " +
                                                   (only_x ? a_.path : b_.path) + " (" +
                                                   describe(only_x ? i->second : j->second) + ")");
            }
            if (only_x)
              ++i;
            else
              ++j;
          } else {
            compare_json(i->second, j->second, path);
            ++i;
            ++j;
          }
          path.pop_back();
        }
        return;
      }
      default:
        if (x.boolean != y.boolean || x.text != y.text) {
          report(result_.json_differences, where + ": " + describe(x) + " vs " + describe(y));
        }
    }
  }

  //! The JSON pointer of `path`, with the role of the accessor it lies in.
  std::string located(const std::vector<std::string>& path) const {
    std::string text = pointer(path);
    if (path.size() >= 2 && path[0] == "accessors") {
      int index = -1;
      std::from_chars(path[1].data(), path[1].data() + path[1].size(), index);
      if (index >= 0 && index < static_cast<int>(a_.model.accessors.size())) {
        text += " (" + role(index) + ")";
      }
    }
    return text;
  }

  //! What accessor `index` of file A is for, e.g. "mesh 0 primitive 0 target 3 NORMAL".
  std::string role(int index) const {
    const tinygltf::Model& model = a_.model;
    for (std::size_t m = 0; m < model.meshes.size(); ++m) {
      for (std::size_t p = 0; p < model.meshes[m].primitives.size(); ++p) {
        const tinygltf::Primitive& primitive = model.meshes[m].primitives[p];
        const std::string prefix = "mesh " + std::to_string(m) + " primitive " + std::to_string(p);
        if (primitive.indices == index) return prefix + " indices";
        for (const auto& [name, accessor] : primitive.attributes) {
          if (accessor == index) return prefix + " " + name;
        }
        for (std::size_t t = 0; t < primitive.targets.size(); ++t) {
          for (const auto& [name, accessor] : primitive.targets[t]) {
            if (accessor == index) return prefix + " target " + std::to_string(t) + " " + name;
          }
        }
      }
    }
    for (std::size_t a = 0; a < model.animations.size(); ++a) {
      for (std::size_t s = 0; s < model.animations[a].samplers.size(); ++s) {
        const tinygltf::AnimationSampler& sampler = model.animations[a].samplers[s];
        const std::string prefix =
            "animation " + std::to_string(a) + " sampler " + std::to_string(s);
        if (sampler.input == index) return prefix + " input";
        if (sampler.output == index) return prefix + " output";
      }
    }
    for (std::size_t s = 0; s < model.skins.size(); ++s) {
      if (model.skins[s].inverseBindMatrices == index) {
        return "skin " + std::to_string(s) + " inverseBindMatrices";
      }
    }
    return "unused";
  }

  static std::string component_name(int type, int component) {
    if (type == TINYGLTF_TYPE_SCALAR) return "";
    if (type == TINYGLTF_TYPE_VEC2 || type == TINYGLTF_TYPE_VEC3 || type == TINYGLTF_TYPE_VEC4) {
      return std::string(" ") + "xyzw"[component];
    }
    return " component " + std::to_string(component);
  }

  void compare_accessors() {
    const std::size_t common = std::min(a_.model.accessors.size(), b_.model.accessors.size());
    for (std::size_t index = 0; index < common; ++index) {
      const tinygltf::Accessor& x = a_.model.accessors[index];
      const tinygltf::Accessor& y = b_.model.accessors[index];
      // A different count or type is a JSON difference already.
      if (x.count != y.count || x.type != y.type) continue;
      const std::vector<double> first = decode_accessor(a_.model, static_cast<int>(index), a_.path);
      const std::vector<double> second =
          decode_accessor(b_.model, static_cast<int>(index), b_.path);
      const int components = component_count(x.type);
      ++result_.accessors_compared;
      result_.values_compared += static_cast<long long>(first.size());
      // Integers (indices) exactly; floats and normalized integers within the tolerance.
      const bool integers = x.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !x.normalized &&
                            y.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !y.normalized;
      for (std::size_t i = 0; i < first.size(); ++i) {
        double allowed = 0;
        if (integers ? first[i] == second[i] : close(first[i], second[i], allowed)) continue;
        report(result_.data_differences,
               "accessor " + std::to_string(index) + " (" + role(static_cast<int>(index)) +
                   ") element " + std::to_string(i / components) +
                   component_name(x.type, static_cast<int>(i % components)) + ": " +
                   numbers(first[i], second[i], allowed));
      }
    }
  }

  void compare_images() {
    const std::size_t common = std::min(a_.model.images.size(), b_.model.images.size());
    for (std::size_t index = 0; index < common; ++index) {
      const std::vector<unsigned char>& x = a_.model.images[index].image;
      const std::vector<unsigned char>& y = b_.model.images[index].image;
      ++result_.images_compared;
      if (x == y) continue;
      const auto mismatch = std::mismatch(x.begin(), x.end(), y.begin(), y.end());
      report(result_.data_differences,
             "image " + std::to_string(index) + ": " + std::to_string(x.size()) + " vs " +
                 std::to_string(y.size()) + " bytes, first difference at byte " +
                 std::to_string(mismatch.first - x.begin()));
    }
  }

  const GltfFile& a_;
  const GltfFile& b_;
  const CompareOptions& options_;
  CompareResult result_;
};

}  // namespace

CompareResult compare_gltf_files(const std::string& a, const std::string& b,
                                 const CompareOptions& options) {
  const GltfFile first = load_file(a);
  const GltfFile second = load_file(b);
  return Comparison(first, second, options).run();
}

}  // namespace shellmorph
