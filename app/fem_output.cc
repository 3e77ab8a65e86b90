#include <app/fem_output.h>

#include <deal.II/base/mpi.h>

#include <iomanip>
#include <sstream>

namespace sphfem::app
{
  /// The FE cells as an ASCII VTU of quadrilaterals with the cell fields the pictures use.
  std::string mesh_text(const fem::ExplicitElastodynamics &fem)
  {
    using Cell = fem::ExplicitElastodynamics::CellPicture;
    // Every rank's cells on rank 0, 16 numbers a cell.
    std::vector<Cell> cells = fem.cell_pictures();
    if (fem.n_ranks() > 1)
      {
        std::vector<double> mine;
        for (const auto &c : cells)
          {
            for (const auto &x : c.corners)
              mine.insert(mine.end(), {x[0], x[1]});
            mine.insert(mine.end(), {c.stress[0], c.stress[1], c.stress[2], c.stress[3],
                                     c.velocity[0], c.velocity[1], c.density, double(c.body)});
          }
        const auto all = dealii::Utilities::MPI::gather(MPI_COMM_WORLD, mine, 0);
        if (dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) != 0)
          return "";
        cells.clear();
        for (const auto &part : all)
          for (std::size_t k = 0; k + 16 <= part.size(); k += 16)
            {
              Cell c;
              for (unsigned int v = 0; v < 4; ++v)
                c.corners[v] = dealii::Point<2>(part[k + 2 * v], part[k + 2 * v + 1]);
              c.stress   = {{part[k + 8], part[k + 9], part[k + 10], part[k + 11]}};
              c.velocity = dealii::Tensor<1, 2>({part[k + 12], part[k + 13]});
              c.density  = part[k + 14];
              c.body     = static_cast<unsigned int>(part[k + 15]);
              cells.push_back(c);
            }
      }
    std::ostringstream out;
    out << std::setprecision(10);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">\n"
        << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << 4 * cells.size()
        << "\" NumberOfCells=\"" << cells.size() << "\">\n<Points>\n"
        << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const auto &c : cells)
      for (const auto &x : c.corners)
        out << x[0] << " " << x[1] << " 0\n";
    out << "</DataArray>\n</Points>\n<Cells>\n"
        << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < 4 * cells.size(); ++k)
      out << k << (k % 4 == 3 ? "\n" : " ");
    out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < cells.size(); ++k)
      out << 4 * (k + 1) << "\n";
    out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < cells.size(); ++k)
      out << "9\n";
    out << "</DataArray>\n</Cells>\n<CellData>\n";
    auto field = [&](const std::string &name, const auto &value) {
      out << "<DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
      for (const auto &c : cells)
        out << value(c) << "\n";
      out << "</DataArray>\n";
    };
    field("density", [](const Cell &c) { return c.density; });
    field("pressure", [](const Cell &c) { return -(c.stress[0] + c.stress[1] + c.stress[3]) / 3.0; });
    field("von_mises", [](const Cell &c) { return materials::LinearElastic::von_mises(c.stress); });
    field("speed", [](const Cell &c) { return c.velocity.norm(); });
    field("body", [](const Cell &c) { return double(c.body); });
    out << "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    return out.str();
  }
} // namespace sphfem::app
