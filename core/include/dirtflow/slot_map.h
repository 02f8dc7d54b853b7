// A thread-safe table of named, typed values. Frames carry one (the slots the
// stages fill in); a run carries one for scene-level data (labels, grid).
#pragma once

#include <any>
#include <mutex>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <unordered_map>
#include <vector>

namespace dirtflow {

/// Human-readable (demangled) name of a type, used in slot contracts and errors.
std::string demangle(const char* mangled);

template <class T>
std::string type_name() {
  return demangle(typeid(T).name());
}

/// A typed key into a SlotMap. Declare once, as a constant, and use everywhere:
///   inline const Slot<cv::Mat> kFloorMask{"floor_mask"};
template <class T>
struct Slot {
  using Type = T;
  const char* name;
};

/// Thrown when a slot is read that was never written, or with the wrong type.
class SlotError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

class SlotMap {
 public:
  SlotMap() = default;
  SlotMap(const SlotMap&) = delete;
  SlotMap& operator=(const SlotMap&) = delete;

  /// Stores (or replaces) a value.
  template <class T>
  void set(const Slot<T>& slot, T value) {
    std::lock_guard lock(mutex_);
    values_[slot.name] = std::move(value);
  }

  /// The value of a slot; throws SlotError naming the slot if it is missing or of
  /// another type. The reference stays valid for the map's lifetime unless the
  /// same slot is set again (the graph validator forbids that while it is read).
  template <class T>
  const T& get(const Slot<T>& slot) const {
    if (const T* value = find(slot)) return *value;
    std::lock_guard lock(mutex_);
    auto it = values_.find(slot.name);
    if (it == values_.end())
      throw SlotError("slot '" + std::string(slot.name) + "' was never written");
    throw SlotError("slot '" + std::string(slot.name) + "' holds " +
                    demangle(it->second.type().name()) + ", not " + type_name<T>());
  }

  /// Pointer to the value, or nullptr when missing or of another type.
  template <class T>
  const T* find(const Slot<T>& slot) const {
    std::lock_guard lock(mutex_);
    auto it = values_.find(slot.name);
    return it == values_.end() ? nullptr : std::any_cast<T>(&it->second);
  }

  /// Mutable access for a stage that owns the slot (wrote it) and updates it in place.
  template <class T>
  T* find_mutable(const Slot<T>& slot) {
    std::lock_guard lock(mutex_);
    auto it = values_.find(slot.name);
    return it == values_.end() ? nullptr : std::any_cast<T>(&it->second);
  }

  bool has(const char* name) const {
    std::lock_guard lock(mutex_);
    return values_.count(name) != 0;
  }
  std::vector<std::string> names() const;

 private:
  mutable std::mutex mutex_;
  // unordered_map keeps references to elements valid across inserts.
  std::unordered_map<std::string, std::any> values_;
};

}  // namespace dirtflow
