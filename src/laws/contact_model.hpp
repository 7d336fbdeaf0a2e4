// Which contact law a scenario names.
#pragma once

namespace tribo {

// The contact law: each has its row, in this order, in laws/registry.hpp.
enum class ContactModel { HertzMindlin, Linear };

}  // namespace tribo
