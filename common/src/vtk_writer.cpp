#include "rbc/vtk_writer.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <filesystem>
#include <sstream>

#include "rbc/io.hpp"

namespace rbc::vtk {
namespace {

vtkNew<vtkDoubleArray> make_array(const Field& f, vtkIdType count, const std::string& file) {
  if (f.data.size() != static_cast<size_t>(f.components * count))
    throw io::IoError(file + ": field " + f.name + " has the wrong size");
  vtkNew<vtkDoubleArray> a;
  a->SetName(f.name.c_str());
  a->SetNumberOfComponents(f.components);
  a->SetNumberOfTuples(count);
  std::copy(f.data.begin(), f.data.end(), a->GetPointer(0));
  return a;
}

vtkNew<vtkPoints> make_points(ConstPointsRef x) {
  vtkNew<vtkPoints> p;
  p->SetDataTypeToDouble();
  p->SetNumberOfPoints(x.cols());
  for (int i = 0; i < x.cols(); ++i) p->SetPoint(i, x(0, i), x(1, i), x(2, i));
  return p;
}

void add_metadata(vtkDataObject* d, const Metadata& m) {
  auto add = [&](const char* name, const std::string& v) {
    vtkNew<vtkStringArray> s;
    s->SetName(name);
    s->InsertNextValue(v);
    d->GetFieldData()->AddArray(s);
  };
  add("version", m.version);
  add("config", m.config_toml);
  vtkNew<vtkDoubleArray> t;
  t->SetName("TimeValue");
  t->InsertNextValue(m.time);
  d->GetFieldData()->AddArray(t);
}

// VTK's writers report a failed write(2) only on their error stream and may still return
// success (a truncated file was committed on a full disk), so the file is built in memory and
// written by io::write_bytes_checked, which checks every write and the close.
template <class Writer>
void write_with(Writer* w, vtkDataObject* d, const std::string& path) {
  io::AtomicFile af(path);
  w->WriteToOutputStringOn();
  w->SetInputData(d);
  w->SetDataModeToAppended();
  w->SetCompressorTypeToZLib();
  w->EncodeAppendedDataOff();
  if (w->Write() != 1 || w->GetErrorCode() != 0) throw io::IoError(path + ": VTK writer failed");
  const std::string bytes = w->GetOutputString();
  if (bytes.empty()) throw io::IoError(path + ": VTK writer produced no data");
  io::write_bytes_checked(af.tmp_path(), path, bytes.data(), bytes.size());
  af.commit();
}

}  // namespace

void write_surface(const std::string& path, const Topology& topo, ConstPointsRef x,
                   const std::vector<Field>& pf, const std::vector<Field>& cf, const Metadata& meta) {
  vtkNew<vtkPolyData> pd;
  pd->SetPoints(make_points(x));
  vtkNew<vtkCellArray> polys;
  for (const auto& t : topo.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    polys->InsertNextCell(3, ids);
  }
  pd->SetPolys(polys);
  for (const auto& f : pf) pd->GetPointData()->AddArray(make_array(f, x.cols(), path));
  for (const auto& f : cf)
    pd->GetCellData()->AddArray(make_array(f, static_cast<vtkIdType>(topo.triangles.size()), path));
  add_metadata(pd, meta);
  vtkNew<vtkXMLPolyDataWriter> w;
  write_with(w.Get(), pd, path);
}

void write_points(const std::string& path, ConstPointsRef x, const std::vector<Field>& pf,
                  const Metadata& meta) {
  vtkNew<vtkUnstructuredGrid> ug;
  ug->SetPoints(make_points(x));
  ug->Allocate(x.cols());
  for (vtkIdType i = 0; i < x.cols(); ++i) ug->InsertNextCell(1 /*VTK_VERTEX*/, 1, &i);
  for (const auto& f : pf) ug->GetPointData()->AddArray(make_array(f, x.cols(), path));
  add_metadata(ug, meta);
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  write_with(w.Get(), ug, path);
}

void write_pvd(const std::string& path, const std::vector<PvdEntry>& entries) {
  std::ostringstream s;
  s.precision(12);
  s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& e : entries)
    s << "    <DataSet timestep=\"" << e.time << "\" part=\"0\" file=\"" << e.file << "\"/>\n";
  s << "  </Collection>\n</VTKFile>\n";
  io::write_text_file(path, s.str());
}

std::string pvd_to_string(const std::vector<PvdEntry>& entries) {
  std::ostringstream s;
  s.precision(17);
  for (const auto& e : entries) s << e.time << ' ' << e.file << '\n';
  return s.str();
}

std::vector<PvdEntry> pvd_from_string(const std::string& text) {
  std::vector<PvdEntry> v;
  std::istringstream s(text);
  double t;
  std::string file;
  while (s >> t >> file) v.push_back({t, file});
  return v;
}

std::vector<PvdEntry> rebased(std::vector<PvdEntry> entries, const std::string& from, const std::string& to) {
  namespace fs = std::filesystem;
  const fs::path a = fs::absolute(from).lexically_normal(), b = fs::absolute(to).lexically_normal();
  if (a == b) return entries;
  for (auto& e : entries)
    if (fs::path(e.file).is_relative()) e.file = (a / e.file).lexically_normal().lexically_relative(b).string();
  return entries;
}

}  // namespace rbc::vtk
