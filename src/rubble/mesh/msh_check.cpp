#include "rubble/mesh/msh_check.h"

#include "rubble/common/error.h"
#include "rubble/common/format.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace rubble::mesh {
namespace {

// gmsh keeps tags in ints in places: a larger tag is truncated or read out
// of bounds.
constexpr std::int64_t max_tag = 2147483647;

struct ElementKind {
  int dim;
  int nodes;
  const char* name;
};

// gmsh's element types 1 to 31 (the table of the MSH format).
const ElementKind* element_kind(std::int64_t type) {
  static const ElementKind kinds[] = {
      {1, 2, "2-node line"},         {2, 3, "3-node triangle"},      {2, 4, "4-node quadrangle"},
      {3, 4, "4-node tetrahedron"},  {3, 8, "8-node hexahedron"},    {3, 6, "6-node prism"},
      {3, 5, "5-node pyramid"},      {1, 3, "3-node line"},          {2, 6, "6-node triangle"},
      {2, 9, "9-node quadrangle"},   {3, 10, "10-node tetrahedron"}, {3, 27, "27-node hexahedron"},
      {3, 18, "18-node prism"},      {3, 14, "14-node pyramid"},     {0, 1, "1-node point"},
      {2, 8, "8-node quadrangle"},   {3, 20, "20-node hexahedron"},  {3, 15, "15-node prism"},
      {3, 13, "13-node pyramid"},    {2, 9, "9-node triangle"},      {2, 10, "10-node triangle"},
      {2, 12, "12-node triangle"},   {2, 15, "15-node triangle"},    {2, 15, "15-node triangle"},
      {2, 21, "21-node triangle"},   {1, 4, "4-node line"},          {1, 5, "5-node line"},
      {1, 6, "6-node line"},         {3, 20, "20-node tetrahedron"}, {3, 35, "35-node tetrahedron"},
      {3, 56, "56-node tetrahedron"}};
  if (type < 1 || type > 31) return nullptr;
  return &kinds[type - 1];
}

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// The lines of the text that are not blank, split into tokens.
class Lines {
public:
  Lines(std::string_view text, const std::string& name) : _text(text), _name(name) {}

  // Moves to the next line that is not blank; false at the end of the text.
  bool next() {
    while (_pos < _text.size()) {
      const auto end = _text.find('\n', _pos);
      const std::string_view line =
          _text.substr(_pos, end == std::string_view::npos ? std::string_view::npos : end - _pos);
      _pos = end == std::string_view::npos ? _text.size() : end + 1;
      ++_number;
      _tokens.clear();
      std::size_t i = 0;
      while (i < line.size()) {
        while (i < line.size() && is_space(line[i])) ++i;
        const std::size_t start = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        if (i > start) _tokens.push_back(line.substr(start, i - start));
      }
      if (!_tokens.empty()) {
        _line = line;
        return true;
      }
    }
    return false;
  }

  const std::vector<std::string_view>& tokens() const { return _tokens; }
  std::size_t size() const { return _tokens.size(); }
  std::string_view operator[](std::size_t i) const { return _tokens[i]; }
  bool is_marker() const { return _tokens[0][0] == '$'; }
  // The line from token i to its end, trailing blanks removed.
  std::string_view rest(std::size_t i) const {
    std::string_view r = _line.substr(static_cast<std::size_t>(_tokens[i].data() - _line.data()));
    while (!r.empty() && is_space(r.back())) r.remove_suffix(1);
    return r;
  }
  int number() const { return _number; }
  const std::string& name() const { return _name; }

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(cat(_name, ":", _number, ": ", message));
  }

private:
  std::string_view _text;
  const std::string& _name;
  std::size_t _pos = 0;
  int _number = 0;
  std::string_view _line;
  std::vector<std::string_view> _tokens;
};

// A short quote of a token for messages.
std::string quote(std::string_view t) {
  return cat("'", t.size() > 40 ? cat(t.substr(0, 40), "...") : std::string(t), "'");
}

class Checker {
public:
  Checker(std::string_view text, const std::string& name) : _l(text, name), _name(name) {}

  void run() {
    bool first = true;
    while (_l.next()) {
      const std::string_view t = _l[0];
      if (first && t != "$MeshFormat")
        throw InputError(cat(_name, ": not a gmsh mesh file (no $MeshFormat header)"));
      if (t[0] != '$') continue; // text between sections: gmsh skips it
      const std::string_view s = t.substr(1);
      if (s == "MeshFormat") {
        if (!first) _l.fail("a second $MeshFormat section");
        format();
      } else if (s == "PhysicalNames") {
        once(_have_names, t);
        physical_names();
      } else if (s == "Entities" && _version == 41) {
        once(_have_entities, t);
        if (_have_nodes) _l.fail("$Entities after $Nodes: MSH 4.1 declares the entities first");
        entities();
      } else if (s == "Nodes") {
        once(_have_nodes, t);
        if (_version == 41 && !_have_entities)
          _l.fail("$Nodes before any $Entities section: MSH 4.1 declares the entities first");
        _version == 41 ? nodes41() : nodes2();
      } else if (s == "Elements") {
        once(_have_elements, t);
        if (!_have_nodes) _l.fail("$Elements before $Nodes: the nodes come first");
        _version == 41 ? elements41() : elements2();
      } else if (s.rfind("End", 0) == 0) {
        _l.fail(cat(quote(t), " closes no section"));
      } else {
        _l.fail(cat("section ", quote(t), " is not read by rubble (a mesh needs only $MeshFormat, ",
                    "$PhysicalNames, ", _version == 41 ? "$Entities, " : "",
                    "$Nodes and $Elements): remove it"));
      }
      first = false;
    }
    if (first) throw InputError(cat(_name, ": not a gmsh mesh file (no $MeshFormat header)"));
    if (!_have_nodes) throw InputError(cat(_name, ": no $Nodes section (the file holds no mesh)"));
    if (!_have_elements)
      throw InputError(cat(_name, ": no $Elements section (the file holds no mesh)"));
  }

private:
  void once(bool& seen, std::string_view section) {
    if (seen) _l.fail(cat("a second ", section, " section"));
    seen = true;
  }

  // Moves to the next data line of `section`; a section marker or the end
  // of the file there means the section holds fewer entries than its counts
  // say. `progress()` describes the entries read ("1 of its 2 elements").
  template <typename P>
  void data(std::string_view section, P&& progress) {
    if (!_l.next())
      throw InputError(
          cat(_name, ": the file ends inside ", section, " after ", progress(), " (truncated?)"));
    if (_l.is_marker())
      _l.fail(cat(section, " ends after ", progress(), " (truncated, or its counts are wrong)"));
  }
  void data(std::string_view section) {
    data(section, [] { return std::string("its header"); });
  }

  // The section's closing line.
  void end_of(std::string_view section) {
    const std::string end = cat("$End", section.substr(1));
    if (!_l.next())
      throw InputError(cat(_name, ": the file ends inside ", section, " (no ", end, ")"));
    if (_l[0] != end)
      _l.fail(cat("expected ", end, ", got ", quote(_l.rest(0)), " (", section,
                  " holds more entries than its counts say?)"));
  }

  void want(std::size_t n, const std::string& what) {
    if (_l.size() != n)
      _l.fail(cat(what, ": expected ", n, n == 1 ? " number" : " numbers", ", got ", _l.size()));
  }

  // An integer from lo to hi; `what()` names it in a message.
  template <typename W>
  std::int64_t integer(std::string_view t, std::int64_t lo, std::int64_t hi, W&& what) {
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc() && end == t.data() + t.size()) {
      if (v >= lo && v <= hi) return v;
      _l.fail(
          cat(what(), " ", v, " is out of range (must be an integer from ", lo, " to ", hi, ")"));
    }
    _l.fail(
        cat(what(), " ", quote(t), " is not an integer",
            ec == std::errc::result_out_of_range ? cat(" from ", lo, " to ", hi) : std::string()));
  }
  std::int64_t integer(std::string_view t, std::int64_t lo, std::int64_t hi, const char* what) {
    return integer(t, lo, hi, [&] { return std::string(what); });
  }
  std::int64_t count(std::string_view t, const char* what) { return integer(t, 0, max_tag, what); }
  template <typename W>
  std::int64_t tag(std::string_view t, W&& what) {
    return integer(t, 1, max_tag, what);
  }

  template <typename W>
  void real(std::string_view t, W&& what) {
    double v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc() && end == t.data() + t.size() && std::isfinite(v)) return;
    _l.fail(cat(what(), " ", quote(t), " is not a finite number"));
  }

  void format() {
    data("$MeshFormat");
    want(3, "$MeshFormat: VERSION FILE-TYPE DATA-SIZE (4.1 0 8)");
    const std::string_view v = _l[0];
    if (v == "4.1")
      _version = 41;
    else if (v == "2.2" || v == "2.1" || v == "2.0" || v == "2")
      _version = 2;
    else
      _l.fail(cat("MSH version ", quote(v),
                  " is not read: rubble reads ASCII MSH 4.1 and 2.2 (save the mesh in one of "
                  "them)"));
    if (_l[1] == "1")
      _l.fail("binary .msh files are not read (their numbers cannot be checked before gmsh reads "
              "them): save the mesh as ASCII (gmsh option Mesh.Binary = 0)");
    if (_l[1] != "0") _l.fail(cat("file type ", quote(_l[1]), ": must be 0 (ASCII)"));
    if (_l[2] != "8") _l.fail(cat("data size ", quote(_l[2]), ": must be 8"));
    end_of("$MeshFormat");
  }

  void physical_names() {
    data("$PhysicalNames");
    want(1, "$PhysicalNames: the number of names");
    const auto n = count(_l[0], "the number of physical names");
    std::set<std::pair<std::int64_t, std::int64_t>> seen;
    for (std::int64_t i = 0; i < n; ++i) {
      data("$PhysicalNames", [&] { return cat(i, " of its ", n, " names"); });
      if (_l.size() < 3) _l.fail("expected DIMENSION TAG \"NAME\"");
      const auto dim = integer(_l[0], 0, 3, "the dimension");
      const auto t = tag(_l[1], [] { return std::string("the physical tag"); });
      const std::string_view name = _l.rest(2);
      if (name.size() < 2 || name.front() != '"' || name.back() != '"')
        _l.fail(cat("the name of physical group (dimension ", dim, ", tag ", t,
                    ") must be in double quotes, got ", quote(name)));
      if (!seen.emplace(dim, t).second)
        _l.fail(cat("physical group (dimension ", dim, ", tag ", t, ") is named twice"));
    }
    end_of("$PhysicalNames");
  }

  void entities() {
    data("$Entities");
    want(4, "$Entities: numPoints numCurves numSurfaces numVolumes");
    std::int64_t n[4];
    for (int d = 0; d < 4; ++d) n[d] = count(_l[d], "the number of entities");
    static const char* kind[4] = {"point", "curve", "surface", "volume"};
    for (int d = 0; d < 4; ++d)
      for (std::int64_t i = 0; i < n[d]; ++i) {
        data("$Entities", [&] { return cat(i, " of its ", n[d], " ", kind[d], "s"); });
        // point: tag x y z numPhysicals physicals...; others: tag, a box of
        // 6 numbers, numPhysicals physicals..., numBounding bounding...
        const std::size_t nbox = d == 0 ? 3 : 6;
        if (_l.size() < 2 + nbox + (d > 0))
          _l.fail(
              cat("$Entities: a ", kind[d], " needs at least ", 2 + nbox + (d > 0), " numbers"));
        const auto t = tag(_l[0], [&] { return cat("the ", kind[d], " tag"); });
        for (std::size_t k = 1; k <= nbox; ++k)
          real(_l[k], [&] { return cat(kind[d], " ", t, ": coordinate"); });
        const std::size_t ip = 1 + nbox;
        const auto np =
            integer(_l[ip], 0, max_tag, [&] { return cat(kind[d], " ", t, ": physical count"); });
        const std::size_t ib = ip + 1 + static_cast<std::size_t>(np);
        if (_l.size() < ib + (d > 0))
          _l.fail(cat(kind[d], " ", t, ": lists ", _l.size() - ip - 1, " physical tags, expected ",
                      np));
        for (std::size_t k = ip + 1; k < ib; ++k)
          tag(_l[k], [&] { return cat(kind[d], " ", t, ": physical tag"); });
        std::size_t end = ib;
        if (d > 0) {
          const auto nb = integer(_l[ib], 0, max_tag,
                                  [&] { return cat(kind[d], " ", t, ": bounding entity count"); });
          end = ib + 1 + static_cast<std::size_t>(nb);
          if (_l.size() < end)
            _l.fail(cat(kind[d], " ", t, ": lists ", _l.size() - ib - 1,
                        " bounding entities, expected ", nb));
          for (std::size_t k = ib + 1; k < end; ++k) {
            // The sign of a bounding entity's tag gives its orientation.
            const auto b = integer(_l[k], -max_tag, max_tag, [&] {
              return cat(kind[d], " ", t, ": bounding ", kind[d - 1]);
            });
            if (b == 0 || !_entities.count({d - 1, b < 0 ? -b : b}))
              _l.fail(cat(kind[d], " ", t, ": bounding ", kind[d - 1], " ", b,
                          " is not declared before it"));
          }
        }
        if (_l.size() != end)
          _l.fail(cat(kind[d], " ", t, ": ", _l.size() - end, " numbers too many"));
        if (!_entities.emplace(d, t).second) _l.fail(cat(kind[d], " ", t, " is declared twice"));
      }
    end_of("$Entities");
  }

  void entity_declared(std::int64_t dim, std::int64_t t, const char* what) {
    if (!_entities.count({static_cast<int>(dim), t}))
      _l.fail(cat(what, " on entity (dimension ", dim, ", tag ", t,
                  "), which $Entities does not declare"));
  }

  // Node tags with the lines that define them, sorted; duplicates refused.
  void sort_nodes() {
    std::sort(_nodes.begin(), _nodes.end());
    for (std::size_t i = 1; i < _nodes.size(); ++i)
      if (_nodes[i].first == _nodes[i - 1].first)
        throw InputError(cat(_name, ":", _nodes[i].second, ": node tag ", _nodes[i].first,
                             " is defined twice (also on line ", _nodes[i - 1].second, ")"));
  }
  bool has_node(std::int64_t t) const {
    const auto it = std::lower_bound(_nodes.begin(), _nodes.end(), std::make_pair(t, 0));
    return it != _nodes.end() && it->first == t;
  }
  void unique_elements(std::vector<std::pair<std::int64_t, int>>& e) const {
    std::sort(e.begin(), e.end());
    for (std::size_t i = 1; i < e.size(); ++i)
      if (e[i].first == e[i - 1].first)
        throw InputError(cat(_name, ":", e[i].second, ": element tag ", e[i].first,
                             " is used twice (also on line ", e[i - 1].second, ")"));
  }

  // The node tags an element names, from token `first` on.
  void element_nodes(std::int64_t e, const ElementKind& k, std::size_t first) {
    if (_l.size() != first + static_cast<std::size_t>(k.nodes))
      _l.fail(cat("element ", e, " (", k.name, ") lists ",
                  _l.size() > first ? _l.size() - first : 0, " node tags, expected ", k.nodes));
    for (std::size_t i = first; i < _l.size(); ++i) {
      const auto t = tag(_l[i], [&] { return cat("element ", e, ": node tag"); });
      if (!has_node(t))
        _l.fail(cat("element ", e, " names node tag ", t, ", which $Nodes does not define"));
    }
  }

  // The header's tag range must be that of the entries: gmsh sizes tables by it.
  void check_range(int header_line, const char* what, std::int64_t lo, std::int64_t hi,
                   const std::vector<std::pair<std::int64_t, int>>& sorted) const {
    if (sorted.empty()) return;
    if (sorted.front().first != lo || sorted.back().first != hi)
      throw InputError(cat(_name, ":", header_line, ": the header gives the ", what, " tags as ",
                           lo, " to ", hi, ", but they run from ", sorted.front().first, " to ",
                           sorted.back().first));
  }

  void nodes41() {
    data("$Nodes");
    const int header = _l.number();
    want(4, "$Nodes: numEntityBlocks numNodes minNodeTag maxNodeTag");
    const auto nblocks = count(_l[0], "the number of node blocks");
    const auto nnodes = count(_l[1], "the number of nodes");
    const auto lo = count(_l[2], "the smallest node tag");
    const auto hi = count(_l[3], "the largest node tag");
    std::int64_t total = 0;
    for (std::int64_t b = 0; b < nblocks; ++b) {
      data("$Nodes", [&] { return cat(b, " of its ", nblocks, " node blocks"); });
      want(4, "node block: entityDim entityTag parametric numNodesInBlock");
      const auto dim = integer(_l[0], 0, 3, "the node block's entity dimension");
      const auto ent = tag(_l[1], [] { return std::string("the node block's entity tag"); });
      const auto parametric = integer(_l[2], 0, 1, "the node block's parametric flag");
      const auto n = count(_l[3], "the node block's number of nodes");
      entity_declared(dim, ent, "node block");
      if (parametric && dim == 3) _l.fail("a node block of a volume cannot be parametric");
      if (n > nnodes - total)
        _l.fail(cat("the node blocks hold more than the ", nnodes, " nodes the header gives"));
      const std::size_t first = _nodes.size();
      for (std::int64_t i = 0; i < n; ++i) {
        data("$Nodes", [&] { return cat(i, " of the ", n, " node tags of a block"); });
        want(1, "a node tag");
        _nodes.emplace_back(tag(_l[0], [] { return std::string("node tag"); }), _l.number());
      }
      const std::size_t ncoord = 3 + (parametric ? static_cast<std::size_t>(dim) : 0);
      for (std::int64_t i = 0; i < n; ++i) {
        data("$Nodes", [&] { return cat(i, " of the ", n, " node coordinates of a block"); });
        const auto node = _nodes[first + static_cast<std::size_t>(i)].first;
        want(ncoord, cat("node ", node, ": coordinates"));
        for (std::size_t k = 0; k < ncoord; ++k)
          real(_l[k], [&] { return cat("node ", node, ": coordinate"); });
      }
      total += n;
    }
    if (total != nnodes)
      throw InputError(cat(_name, ":", header, ": the header gives ", nnodes,
                           " nodes, the blocks hold ", total));
    end_of("$Nodes");
    sort_nodes();
    check_range(header, "node", lo, hi, _nodes);
  }

  void elements41() {
    data("$Elements");
    const int header = _l.number();
    want(4, "$Elements: numEntityBlocks numElements minElementTag maxElementTag");
    const auto nblocks = count(_l[0], "the number of element blocks");
    const auto nelem = count(_l[1], "the number of elements");
    const auto lo = count(_l[2], "the smallest element tag");
    const auto hi = count(_l[3], "the largest element tag");
    std::vector<std::pair<std::int64_t, int>> tags;
    std::int64_t total = 0;
    for (std::int64_t b = 0; b < nblocks; ++b) {
      data("$Elements", [&] { return cat(b, " of its ", nblocks, " element blocks"); });
      want(4, "element block: entityDim entityTag elementType numElementsInBlock");
      const auto dim = integer(_l[0], 0, 3, "the element block's entity dimension");
      const auto ent = tag(_l[1], [] { return std::string("the element block's entity tag"); });
      const auto type = integer(_l[2], 1, max_tag, "the element type");
      const auto n = count(_l[3], "the element block's number of elements");
      const ElementKind* k = element_kind(type);
      if (!k) _l.fail(cat("element type ", type, " is not a gmsh element type rubble knows"));
      if (k->dim != dim)
        _l.fail(cat("a block on an entity of dimension ", dim, " holds elements of type ", type,
                    " (", k->name, ", dimension ", k->dim, ")"));
      entity_declared(dim, ent, "element block");
      if (n > nelem - total)
        _l.fail(cat("the element blocks hold more than the ", nelem, " elements the header gives"));
      for (std::int64_t i = 0; i < n; ++i) {
        data("$Elements", [&] { return cat(total + i, " of its ", nelem, " elements"); });
        const auto e = tag(_l[0], [] { return std::string("element tag"); });
        element_nodes(e, *k, 1);
        tags.emplace_back(e, _l.number());
      }
      total += n;
    }
    if (total != nelem)
      throw InputError(cat(_name, ":", header, ": the header gives ", nelem,
                           " elements, the blocks hold ", total));
    end_of("$Elements");
    unique_elements(tags);
    check_range(header, "element", lo, hi, tags);
  }

  void nodes2() {
    data("$Nodes");
    want(1, "$Nodes: the number of nodes");
    const auto n = count(_l[0], "the number of nodes");
    for (std::int64_t i = 0; i < n; ++i) {
      data("$Nodes", [&] { return cat(i, " of its ", n, " nodes"); });
      const auto node = tag(_l[0], [] { return std::string("node tag"); });
      want(4, cat("node ", node, ": TAG X Y Z"));
      for (std::size_t k = 1; k < 4; ++k)
        real(_l[k], [&] { return cat("node ", node, ": coordinate"); });
      _nodes.emplace_back(node, _l.number());
    }
    end_of("$Nodes");
    sort_nodes();
  }

  void elements2() {
    data("$Elements");
    want(1, "$Elements: the number of elements");
    const auto n = count(_l[0], "the number of elements");
    std::vector<std::pair<std::int64_t, int>> tags;
    for (std::int64_t i = 0; i < n; ++i) {
      data("$Elements", [&] { return cat(i, " of its ", n, " elements"); });
      if (_l.size() < 3) _l.fail("expected TAG TYPE NUM-TAGS TAGS... NODES...");
      const auto e = tag(_l[0], [] { return std::string("element tag"); });
      const auto type = integer(_l[1], 1, max_tag, [&] { return cat("element ", e, ": type"); });
      const ElementKind* k = element_kind(type);
      if (!k)
        _l.fail(cat("element ", e, ": type ", type, " is not a gmsh element type rubble knows"));
      const auto ntags =
          integer(_l[2], 0, 64, [&] { return cat("element ", e, ": the number of tags"); });
      const std::size_t first = 3 + static_cast<std::size_t>(ntags);
      if (_l.size() < first)
        _l.fail(cat("element ", e, " lists ", _l.size() - 3, " tags, expected ", ntags));
      // Tags: physical (0: none), elementary entity, then partitions
      // (negative for ghost cells).
      for (std::size_t j = 3; j < first; ++j)
        integer(_l[j],
                j == 3   ? 0
                : j == 4 ? 1
                         : -max_tag,
                max_tag, [&] {
                  return cat("element ", e, ": ",
                             j == 3   ? "physical tag"
                             : j == 4 ? "elementary tag"
                                      : "partition tag");
                });
      element_nodes(e, *k, first);
      tags.emplace_back(e, _l.number());
    }
    end_of("$Elements");
    unique_elements(tags);
  }

  Lines _l;
  const std::string& _name;
  int _version = 0;
  bool _have_names = false, _have_entities = false, _have_nodes = false, _have_elements = false;
  std::set<std::pair<int, std::int64_t>> _entities;
  std::vector<std::pair<std::int64_t, int>> _nodes;
};

} // namespace

void check_msh_text(std::string_view text, const std::string& name) {
  Checker(text, name).run();
}

void check_msh_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(cat(file.string(), ": cannot be read"));
  std::stringstream s;
  s << in.rdbuf();
  check_msh_text(s.str(), file.string());
}

} // namespace rubble::mesh
