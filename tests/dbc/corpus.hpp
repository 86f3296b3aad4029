#pragma once
// Where the shared real-world material lives (../shared beside the checkout), for the `corpus` tests.
// Those tests skip, with this message, when it is absent: the project must build and test without it.

#include <filesystem>
#include <string>

namespace hilemu::dbc::test {

inline std::filesystem::path shared_directory() { return std::filesystem::path(HILEMU_SHARED_DIR); }

inline bool shared_corpus_present() {
  std::error_code error;
  return std::filesystem::is_directory(shared_directory() / "dbc", error) &&
         std::filesystem::is_directory(shared_directory() / "dbc-vectors", error);
}

inline std::string missing_corpus_message() {
  return "the shared DBC corpus is not available at " + shared_directory().string() +
         " (expected ../shared/dbc and ../shared/dbc-vectors beside the checkout)";
}

}  // namespace hilemu::dbc::test
