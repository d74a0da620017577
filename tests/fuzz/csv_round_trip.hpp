// The properties every CSV reader's fuzz target checks (tests/hal/*_csv_fuzz.cpp): for any
// text, parse(text, source) either gives rows or an error whose message starts "<source>:"
// (file and line); every accepted row holds the reader's invariant (given the row before it,
// nullptr for the first); and the rows, formatted under the header by the writer's formatter,
// parse back to rows the same by same(a, b).
#pragma once

#include <cstddef>
#include <string>

#include "fuzz/fuzz_support.hpp"

namespace vtol::fuzz {

template <class Parse, class Format, class Invariant, class Same>
void check_csv(const std::string& text, const std::string& source, const char* header, Parse parse,
               Format format, Invariant invariant, Same same) {
  const auto rows = parse(text, source);
  if (!rows) {
    require(rows.error().message.rfind(source + ":", 0) == 0, "an error names the file and line");
    return;
  }
  std::string written = std::string(header) + "\n";
  for (std::size_t i = 0; i < rows->size(); ++i) {
    invariant((*rows)[i], i > 0 ? &(*rows)[i - 1] : nullptr);
    written += format((*rows)[i]);
  }
  const auto again = parse(written, "again.csv");
  require(again && again->size() == rows->size(), "the written rows parse");
  for (std::size_t i = 0; i < rows->size(); ++i) {
    require(same((*rows)[i], (*again)[i]), "format -> parse gives the same rows");
  }
}

}  // namespace vtol::fuzz
