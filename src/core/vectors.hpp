// Growing a vector that is resized again and again by small amounts (a list's
// pairs at each rebuild): room for a quarter more is reserved when it must move,
// so the next growths stay in place. A move copies the whole array and faults in
// every page of the new block (about 13 us a page on a virtual machine measured
// here); reserved room is not touched, so it costs no memory until used.
#pragma once
#include <cstddef>

namespace tribo {

template <typename Vector>
void resize_with_room(Vector &v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 4);
  v.resize(n);
}

}  // namespace tribo
