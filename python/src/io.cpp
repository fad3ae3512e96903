// eostab Python bindings, io area: the scenario key table (io/schema.hpp),
// the single source of validation, `eostab list` and docs/scenario-format.md.
#include "common.hpp"
#include "eostab/io/schema.hpp"

namespace eostab::python {

namespace {

const char* type_text(schema::Type t) {
  switch (t) {
    case schema::Type::kReal: return "real";
    case schema::Type::kInteger: return "integer";
    case schema::Type::kOddInteger: return "odd integer";
    case schema::Type::kString: return "string";
    case schema::Type::kChoice: return "choice";
    case schema::Type::kBool: return "bool";
  }
  return "?";
}

}  // namespace

void bind_io(py::module_& m) {
  m.def(
      "keys",
      [] {
        py::list out;
        for (const schema::Section& s : schema::sections()) {
          for (const schema::Param& p : s.params) {
            py::dict d;
            d["section"] = s.path;
            d["title"] = s.title;
            d["key"] = p.key;
            d["path"] = s.path.empty() ? p.key : s.path + "." + p.key;
            d["type"] = type_text(p.type);
            d["unit"] = p.unit;
            d["default"] = p.default_text;
            d["required"] = p.required;
            d["range"] = schema::range_text(p);
            d["choices"] = p.choices;
            d["description"] = p.description;
            out.append(d);
          }
        }
        return out;
      },
      "Every scenario key of the key table (what `eostab list` prints): one dict per key with section,\n"
      "title, key, path, type, unit, default (as the docs print it), required, range, choices, description.");
}

}  // namespace eostab::python
