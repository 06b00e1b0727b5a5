#pragma once

namespace horizon::sim::detail {

// One visitor out of several lambdas, for std::visit over a scene's shapes
// and prints.
template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
// Clang 14 (the fuzz build) cannot deduce an aggregate's template arguments
// without this guide (C++20's P1816, implemented in clang 17).
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

}  // namespace horizon::sim::detail
