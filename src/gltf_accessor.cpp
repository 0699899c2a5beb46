#include "gltf_accessor.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "errors.h"

namespace shellmorph {
namespace {

std::size_t component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

//! One component at `bytes` (little-endian, possibly unaligned).
double read_component(const unsigned char* bytes, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double value = static_cast<std::int8_t>(bytes[0]);
      return normalized ? std::max(value / 127.0, -1.0) : value;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? bytes[0] / 255.0 : bytes[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t raw;
      std::memcpy(&raw, bytes, sizeof(raw));
      return normalized ? std::max(raw / 32767.0, -1.0) : raw;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t raw;
      std::memcpy(&raw, bytes, sizeof(raw));
      return normalized ? raw / 65535.0 : raw;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t raw;
      std::memcpy(&raw, bytes, sizeof(raw));
      return raw;
    }
    default: {
      float raw;
      std::memcpy(&raw, bytes, sizeof(raw));
      return raw;
    }
  }
}

//! Where an element's components lie: matrix columns of 1- and 2-byte
//! components start on 4-byte boundaries (glTF 2.0 §3.6.2.4).
struct ElementLayout {
  int columns = 1;                //!< 1 for scalars and vectors
  int rows = 1;                   //!< components per column
  std::size_t component = 0;      //!< bytes per component
  std::size_t column_stride = 0;  //!< bytes from one column to the next
  std::size_t size() const { return columns * column_stride; }
};

ElementLayout element_layout(int type, int component_type) {
  ElementLayout layout;
  const int components = component_count(type);
  const bool matrix =
      type == TINYGLTF_TYPE_MAT2 || type == TINYGLTF_TYPE_MAT3 || type == TINYGLTF_TYPE_MAT4;
  layout.columns = matrix ? (type == TINYGLTF_TYPE_MAT2   ? 2
                             : type == TINYGLTF_TYPE_MAT3 ? 3
                                                          : 4)
                          : 1;
  layout.rows = components / layout.columns;
  layout.component = component_size(component_type);
  layout.column_stride = layout.rows * layout.component;
  if (matrix) layout.column_stride = (layout.column_stride + 3) / 4 * 4;
  return layout;
}

//! Checked access to the elements of one buffer view.
class ViewReader {
 public:
  ViewReader(const tinygltf::Model& model, int view_index, std::size_t offset,
             std::size_t element_size, std::size_t count, const std::string& what) {
    if (view_index < 0 || view_index >= static_cast<int>(model.bufferViews.size())) {
      throw InputError(what + " refers to buffer view " + std::to_string(view_index) +
                       " (expected one below " + std::to_string(model.bufferViews.size()) + ")");
    }
    const tinygltf::BufferView& view = model.bufferViews[view_index];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size()) ||
        view.byteOffset > model.buffers[view.buffer].data.size() ||
        view.byteLength > model.buffers[view.buffer].data.size() - view.byteOffset) {
      throw InputError(what + ": buffer view " + std::to_string(view_index) +
                       " lies outside its buffer (expected a range inside the buffer's data)");
    }
    stride_ = view.byteStride != 0 ? view.byteStride : element_size;
    // Written so that no product or sum can overflow on absurd counts.
    const bool fits =
        count == 0 || (offset <= view.byteLength && element_size <= view.byteLength - offset &&
                       (count - 1) <= (view.byteLength - offset - element_size) / stride_);
    if (!fits) {
      throw InputError(what + " has " + std::to_string(count) +
                       " elements, more than buffer view " + std::to_string(view_index) +
                       " holds (expected elements inside the buffer view)");
    }
    data_ = model.buffers[view.buffer].data.data() + view.byteOffset + offset;
  }

  const unsigned char* element(std::size_t i) const { return data_ + i * stride_; }

 private:
  const unsigned char* data_ = nullptr;
  std::size_t stride_ = 0;
};

//! One element's components, column by column, into `out`.
void read_element(const unsigned char* element, const ElementLayout& layout, int component_type,
                  bool normalized, double* out) {
  for (int c = 0; c < layout.columns; ++c) {
    for (int r = 0; r < layout.rows; ++r) {
      *out++ = read_component(element + c * layout.column_stride + r * layout.component,
                              component_type, normalized);
    }
  }
}

void apply_sparse(const tinygltf::Model& model, const tinygltf::Accessor& accessor,
                  const ElementLayout& layout, const std::string& what,
                  std::vector<double>& values) {
  const auto& sparse = accessor.sparse;
  const int components = layout.columns * layout.rows;
  if (sparse.count < 1 || static_cast<std::size_t>(sparse.count) > accessor.count) {
    throw InputError(what + " has sparse.count " + std::to_string(sparse.count) +
                     " (expected 1 to the accessor's count " + std::to_string(accessor.count) +
                     ")");
  }
  const std::size_t count = static_cast<std::size_t>(sparse.count);
  const int index_type = sparse.indices.componentType;
  if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
    throw InputError(what + " has sparse indices of component type " + std::to_string(index_type) +
                     " (expected 5121, 5123 or 5125)");
  }
  const ViewReader indices(model, sparse.indices.bufferView, sparse.indices.byteOffset,
                           component_size(index_type), count, what + " (sparse indices)");
  const ViewReader substitutes(model, sparse.values.bufferView, sparse.values.byteOffset,
                               layout.size(), count, what + " (sparse values)");
  for (std::size_t i = 0; i < count; ++i) {
    const double index = read_component(indices.element(i), index_type, false);
    if (index >= static_cast<double>(accessor.count)) {
      throw InputError(what + " sparse index " + std::to_string(i) + " is " +
                       std::to_string(static_cast<std::uint64_t>(index)) +
                       " (expected an element number below " + std::to_string(accessor.count) +
                       ")");
    }
    read_element(substitutes.element(i), layout, accessor.componentType, accessor.normalized,
                 values.data() + static_cast<std::size_t>(index) * components);
  }
}

}  // namespace

int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
    case TINYGLTF_TYPE_MAT2:
      return 4;
    case TINYGLTF_TYPE_MAT3:
      return 9;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

std::string type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "type " + std::to_string(type);
  }
}

std::vector<double> decode_accessor(const tinygltf::Model& model, int index,
                                    const std::string& where, const std::string& role) {
  const std::string what =
      where + ": accessor " + std::to_string(index) + (role.empty() ? "" : " (" + role + ")");
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
    throw InputError(what + " does not exist (expected an accessor index below " +
                     std::to_string(model.accessors.size()) + ")");
  }
  const tinygltf::Accessor& accessor = model.accessors[index];
  const int components = component_count(accessor.type);
  if (components == 0 || component_size(accessor.componentType) == 0) {
    throw InputError(what + " has " + type_name(accessor.type) + " of component type " +
                     std::to_string(accessor.componentType) +
                     " (expected SCALAR, VECn or MATn of 5120, 5121, 5122, 5123, 5125 or 5126)");
  }
  const ElementLayout layout = element_layout(accessor.type, accessor.componentType);
  if (accessor.count > (std::size_t(1) << 32)) {
    throw InputError(what + " has " + std::to_string(accessor.count) +
                     " elements (expected at most 2^32)");
  }
  std::vector<double> values(accessor.count * components, 0.0);
  if (accessor.bufferView >= 0) {
    const ViewReader reader(model, accessor.bufferView, accessor.byteOffset, layout.size(),
                            accessor.count, what);
    for (std::size_t i = 0; i < accessor.count; ++i) {
      read_element(reader.element(i), layout, accessor.componentType, accessor.normalized,
                   values.data() + i * components);
    }
  }
  if (accessor.sparse.isSparse) apply_sparse(model, accessor, layout, what, values);
  return values;
}

}  // namespace shellmorph
