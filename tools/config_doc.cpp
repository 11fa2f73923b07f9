// Writes docs/config.md from the config key table (src/intrude/io/config_schema.cpp).
// Usage: config_doc PATH; run through `cmake --build build --target config-doc`.
#include <fstream>
#include <iostream>

#include "intrude/io/config_schema.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: config_doc PATH (writes the config reference, docs/config.md)\n";
    return 2;
  }
  std::ofstream out(argv[1]);
  out << intrude::config_reference_markdown();
  out.close();
  if (!out) {
    std::cerr << "config_doc: cannot write " << argv[1] << "\n";
    return 1;
  }
  return 0;
}
