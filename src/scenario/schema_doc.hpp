// docs/scenario.md, generated from the schema table.
#pragma once
#include <string>

namespace tribo {
std::string schema_markdown();
}
