// The contact laws: one table, one row each. A law's struct declares its
// scenario name, the keys it needs, its damping calibration, its contact time
// and its force; the schema's choices for contact.model, the loader, the pair
// table, the time step and the force loops all take them from here.
//
// A law is run only through visit_law(), which visits the rows, and
// pair_forces<Law>, which does not compile for a law without one: no model falls
// back to another law.
#pragma once
#include <array>
#include <cstddef>
#include <span>
#include <string_view>
#include <tuple>
#include <type_traits>

#include "laws/hertz_mindlin.hpp"
#include "laws/linear_spring_dashpot.hpp"
#include "core/error.hpp"

namespace tribo {

// In ContactModel order (checked below). A new law: its struct in laws/, a row
// here, its enumerator in ContactModel, its batch kernel in contact/pair_batch.cpp, its
// ClosedForm in tests/unit/test_contact_laws.cpp (docs/ARCHITECTURE.md).
using ContactLawTable = std::tuple<HertzMindlin, LinearSpringDashpot>;

inline constexpr std::size_t kContactLawCount = std::tuple_size_v<ContactLawTable>;

template <typename Law>
inline constexpr bool is_contact_law = []<typename... L>(std::type_identity<std::tuple<L...>>) {
  return (std::is_same_v<Law, L> || ...);
}(std::type_identity<ContactLawTable>{});

// What the set-up reads of a row, without templates.
struct ContactLawInfo {
  ContactModel model;
  std::string_view name;
  std::span<const LawParameter> parameters;
  DampingLaw damping;
  double (*contact_time)(const ImpactEstimate &);
};

inline constexpr std::array<ContactLawInfo, kContactLawCount> kContactLaws =
    []<typename... L>(std::type_identity<std::tuple<L...>>) {
      return std::array<ContactLawInfo, kContactLawCount>{
          ContactLawInfo{L::model, L::name, L::parameters, L::damping, &L::contact_time}...};
    }(std::type_identity<ContactLawTable>{});

static_assert(
    [] {
      for (std::size_t i = 0; i < kContactLawCount; ++i) {
        if (kContactLaws[i].model != static_cast<ContactModel>(i) || kContactLaws[i].name.empty()) return false;
        for (std::size_t j = 0; j < i; ++j)
          if (kContactLaws[j].name == kContactLaws[i].name) return false;
      }
      return true;
    }(),
    "the rows of ContactLawTable are in ContactModel order, each with its own name");

inline const ContactLawInfo &contact_law(ContactModel model) {
  const auto i = static_cast<std::size_t>(model);
  if (i >= kContactLawCount) throw Error("bug: a contact model without a row in laws/registry.hpp");
  return kContactLaws[i];
}

// The row of a scenario's contact.model, or null.
inline const ContactLawInfo *find_contact_law(std::string_view name) {
  for (const auto &law : kContactLaws)
    if (law.name == name) return &law;
  return nullptr;
}

namespace detail {

inline constexpr auto kContactLawChoiceChars = [] {
  constexpr std::size_t size = [] {
    std::size_t n = kContactLawCount - 1;  // the separators
    for (const auto &law : kContactLaws) n += law.name.size();
    return n;
  }();
  std::array<char, size> out{};
  std::size_t k = 0;
  for (const auto &law : kContactLaws) {
    if (k > 0) out[k++] = '|';
    for (char c : law.name) out[k++] = c;
  }
  return out;
}();

template <std::size_t I, typename F>
decltype(auto) visit_row(ContactModel model, F &f) {
  using Law = std::tuple_element_t<I, ContactLawTable>;
  if constexpr (I + 1 < kContactLawCount) {
    if (model != Law::model) return visit_row<I + 1>(model, f);
  } else {
    if (model != Law::model) throw Error("bug: a contact model without a row in laws/registry.hpp");
  }
  return f(std::type_identity<Law>{});
}

}  // namespace detail

// The schema's choices for contact.model: the names, '|'-separated, in table order.
inline constexpr std::string_view kContactLawChoices{detail::kContactLawChoiceChars.data(),
                                                     detail::kContactLawChoiceChars.size()};

// f(std::type_identity<Law>{}) for the law of `model`; returns what f returns.
template <typename F>
decltype(auto) visit_law(ContactModel model, F &&f) {
  return detail::visit_row<0>(model, f);
}

}  // namespace tribo
