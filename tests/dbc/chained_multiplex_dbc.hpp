#pragma once
// A generated DBC with one 64-byte message whose signals form a multiplexer chain as long as the
// file (issue 10: the overlap check was O(n^4) on such files). X0 is the multiplexer; at level k,
// X<k> (value 0 of X<k-1>, itself a multiplexer) and Y<k> (value 1 of X<k-1>) share bit k % 512.
// The siblings exclude each other, as do Y<k> and everything below X<k>, but X<k> and Y<k> conflict
// with every X<m> on the same bit above them: from level 512 on, each signal warns once.

#include <cstddef>
#include <string>

namespace hilemu::dbc::test {

inline constexpr std::size_t chain_bits = 512;

// The line of the SG_ for X<level> (level >= 1) is 2 * level + 2 (X0 is on line 3).
inline std::string chained_multiplex_dbc(std::size_t signal_count) {
  std::string sg = "BU_: ECU\nBO_ 256 CHAIN: 64 ECU\n SG_ X0 M : 0|1@1+ (1,0) [0|1] \"\" ECU\n";
  std::string mul;
  std::size_t count = 1;
  for (std::size_t level = 1; count < signal_count; ++level) {
    const std::string bit = std::to_string(level % chain_bits);
    const std::string suffix = std::to_string(level);
    const std::string above = std::to_string(level - 1);
    for (const bool is_switch : {true, false}) {
      if (count == signal_count) break;
      std::string name(1, is_switch ? 'X' : 'Y');
      name += suffix;
      sg.append(" SG_ ").append(name).append(is_switch ? " m0M : " : " m1 : ").append(bit);
      sg.append("|1@1+ (1,0) [0|1] \"\" ECU\n");
      mul.append("SG_MUL_VAL_ 256 ").append(name).append(" X").append(above).append(is_switch ? " 0-0;\n" : " 1-1;\n");
      ++count;
    }
  }
  return sg + mul;
}

}  // namespace hilemu::dbc::test
