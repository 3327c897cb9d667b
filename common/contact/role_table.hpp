#pragma once
// Compile-time composition of role slots: every combination of one choice per slot becomes one
// entry of a table, and a model's flags give the entry's index. Generic over the slots, so the
// table grows by itself when a slot or a choice is added to the role list.
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "contact/role_kit.hpp"

namespace adh::contact {

template <class... Roles>
struct Choices {
  static constexpr std::size_t kSize = sizeof...(Roles);
  template <std::size_t K>
  using At = std::tuple_element_t<K, std::tuple<Roles...>>;

  // The index of the one role of this slot that the flags choose.
  static std::size_t chosen_index(const ModelFlags& f) {
    std::size_t index = kSize, hits = 0, k = 0;
    ((Roles::chosen(f) ? (index = k, ++hits, ++k) : ++k), ...);
    if (hits != 1) {
      throw std::logic_error(std::to_string(hits) + " roles of one contact slot are chosen by the model's flags; "
                             "exactly one must be");
    }
    return index;
  }

  // The roles' names, in the slot's order: what a spec may say for the slot.
  static std::string names() {
    std::string out;
    ((out += (out.empty() ? "" : ", ") + std::string(Roles::kName)), ...);
    return out;
  }
  static bool has_name(const std::string& name) { return ((name == Roles::kName) || ...); }
};

// A slot whose role is either absent or present.
template <class Role>
using OnOff = Choices<Off<Role>, Role>;

template <class... SlotChoices>
struct Slots {};

template <class... Picked>
struct Picks {};

namespace detail {
// The roles of table entry I: slot 0 is the least significant digit, in the radix of slot sizes.
template <std::size_t I, class Done, class... Rest>
struct Decode;
template <std::size_t I, class... Picked>
struct Decode<I, Picks<Picked...>> {
  template <template <class...> class Entry>
  using Apply = Entry<Picked...>;
};
template <std::size_t I, class... Picked, class Slot, class... Rest>
struct Decode<I, Picks<Picked...>, Slot, Rest...>
    : Decode<I / Slot::kSize, Picks<Picked..., typename Slot::template At<I % Slot::kSize>>, Rest...> {};
}  // namespace detail

// Entry<Roles...>::value for every combination, and the index of the flags' combination.
template <class Value, template <class...> class Entry, class SlotList>
struct RoleTable;

template <class Value, template <class...> class Entry, class... SlotChoices>
struct RoleTable<Value, Entry, Slots<SlotChoices...>> {
  static constexpr std::size_t kSize = (SlotChoices::kSize * ...);

  static std::size_t index(const ModelFlags& f) {
    std::size_t index = 0, stride = 1;
    ((index += stride * SlotChoices::chosen_index(f), stride *= SlotChoices::kSize), ...);
    return index;
  }
  static Value lookup(const ModelFlags& f) { return table[index(f)]; }

 private:
  template <std::size_t... I>
  static constexpr std::array<Value, kSize> make(std::index_sequence<I...>) {
    return {detail::Decode<I, Picks<>, SlotChoices...>::template Apply<Entry>::value...};
  }
  static constexpr std::array<Value, kSize> table = make(std::make_index_sequence<kSize>{});
};

}  // namespace adh::contact
