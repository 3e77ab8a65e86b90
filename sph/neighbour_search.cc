#include <base/parallel.h>
#include <sph/neighbour_search.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sphfem::sph
{
  template <int dim>
  void CellList<dim>::find_pairs(const std::vector<Vector<dim>> &x,
                                 const std::vector<double> &     h,
                                 const unsigned int              n,
                                 const double                    support_factor,
                                 const Periodicity<dim> &        periodicity,
                                 std::vector<Pair> &             pairs,
                                 const double                    skin)
  {
    if (n == 0)
      {
        pairs.clear();
        return;
      }
    const double h_max = *std::max_element(h.begin(), h.begin() + n);
    const double width = support_factor * h_max + skin; // >= every pair's interaction radius

    // Grid over the particles' bounding box (or the period in periodic directions).
    std::array<double, dim> lo, cell;
    std::size_t             total = 1;
    for (unsigned int d = 0; d < dim; ++d)
      {
        if (periodicity.period[d] > 0.0)
          {
            if (periodicity.period[d] < 2.0 * width)
              throw std::runtime_error("periodic length " + std::to_string(periodicity.period[d]) +
                                       " is shorter than two interaction radii (" +
                                       std::to_string(2.0 * width) + ")");
            lo[d]      = periodicity.lower[d];
            n_cells[d] = std::max(1u, static_cast<unsigned int>(periodicity.period[d] / width));
            cell[d]    = periodicity.period[d] / n_cells[d];
          }
        else
          {
            double a = std::numeric_limits<double>::max(), b = -a;
            for (unsigned int i = 0; i < n; ++i)
              {
                a = std::min(a, x[i][d]);
                b = std::max(b, x[i][d]);
              }
            lo[d] = a;
            // Cells no narrower than the interaction radius; at most about (8 n)^(1/dim) per
            // direction, so a stray particle far away cannot make the grid huge.
            const auto cap = static_cast<unsigned int>(std::pow(8.0 * n, 1.0 / dim)) + 1;
            n_cells[d] = std::clamp(static_cast<unsigned int>(std::min((b - a) / width, 1e9)), 1u, cap);
            cell[d]    = std::max((b - a) / n_cells[d], width);
          }
        total *= n_cells[d];
      }

    // Counting sort of the particles by cell.
    cell_of.resize(n);
    cell_start.assign(total + 1, 0);
    for (unsigned int i = 0; i < n; ++i)
      {
        std::size_t c = 0;
        for (int d = dim - 1; d >= 0; --d)
          {
            double s = (x[i][d] - lo[d]) / cell[d];
            if (periodicity.period[d] > 0.0)
              s -= n_cells[d] * std::floor(s / n_cells[d]);
            const unsigned int k =
              std::min(n_cells[d] - 1, static_cast<unsigned int>(std::max(s, 0.0)));
            c = c * n_cells[d] + k;
          }
        cell_of[i] = static_cast<unsigned int>(c);
        ++cell_start[c + 1];
      }
    for (std::size_t c = 0; c < total; ++c)
      cell_start[c + 1] += cell_start[c];
    sorted.resize(n);
    {
      std::vector<unsigned int> fill(cell_start.begin(), cell_start.end() - 1);
      for (unsigned int i = 0; i < n; ++i)
        sorted[fill[cell_of[i]]++] = i;
    }

    x_sorted.resize(n);
    h_sorted.resize(n);
    base::parallel_for(n, [&](const std::size_t a) {
      x_sorted[a] = x[sorted[a]];
      h_sorted[a] = h[sorted[a]];
    }, 4096);
    bool periodic = false;
    for (unsigned int d = 0; d < dim; ++d)
      periodic = periodic || periodicity.period[d] > 0.0;
    const double half_support = 0.5 * support_factor;

    // Blocks of consecutive cells (about 2048 particles each, a number that depends on the
    // particles only) are searched in parallel, each into its own buffer; the buffers are
    // joined in block order, so the pair list is the same for any number of threads: cell by
    // cell, each cell with the neighbour cells c' >= c in increasing order.
    const std::size_t cells_per_block =
      std::max<std::size_t>(1, (2048 * total) / std::max<std::size_t>(n, 1));
    const std::size_t n_blocks = (total + cells_per_block - 1) / cells_per_block;
    block_pairs.resize(n_blocks);
    block_count.assign(n_blocks, 0);
    base::for_each_block(total, cells_per_block, [&](const std::size_t c_begin, const std::size_t c_end) {
      const std::size_t  block = c_begin / cells_per_block;
      std::vector<Pair> &out   = block_pairs[block];
      std::size_t        count = 0;
      std::array<unsigned int, dim> index;
      std::array<std::size_t, 27>   stencil;
      for (std::size_t c = c_begin; c < c_end; ++c)
        {
          if (cell_start[c] == cell_start[c + 1])
            continue;
          std::size_t rest = c;
          for (unsigned int d = 0; d < dim; ++d)
            {
              index[d] = rest % n_cells[d];
              rest /= n_cells[d];
            }
          unsigned int n_stencil = 0;
          constexpr int n_offsets = dim == 1 ? 3 : (dim == 2 ? 9 : 27);
          for (int o = 0; o < n_offsets; ++o)
            {
              int         code = o;
              std::size_t nc = 0, stride = 1;
              bool        inside = true;
              for (unsigned int d = 0; d < dim; ++d)
                {
                  int k = static_cast<int>(index[d]) + (code % 3) - 1;
                  code /= 3;
                  if (k < 0 || k >= static_cast<int>(n_cells[d]))
                    {
                      if (periodicity.period[d] > 0.0)
                        k = (k + n_cells[d]) % n_cells[d];
                      else
                        inside = false;
                    }
                  nc += k * stride;
                  stride *= n_cells[d];
                }
              if (inside && nc >= c)
                stencil[n_stencil++] = nc;
            }
          std::sort(stencil.begin(), stencil.begin() + n_stencil);
          n_stencil = std::unique(stencil.begin(), stencil.begin() + n_stencil) - stencil.begin();

          for (unsigned int s = 0; s < n_stencil; ++s)
            {
              const std::size_t nc = stencil[s];
              // Room for every candidate, so that the inner loop writes without a branch.
              const std::size_t n_candidates = std::size_t(cell_start[c + 1] - cell_start[c]) *
                                               (cell_start[nc + 1] - cell_start[nc]);
              if (count + n_candidates > out.size())
                out.resize(std::max(2 * out.size(), count + n_candidates));
              Pair *const buffer = out.data();
              for (unsigned int a = cell_start[c]; a < cell_start[c + 1]; ++a)
                {
                  const unsigned int first = (nc == c) ? a + 1 : cell_start[nc];
                  const Vector<dim>  xa    = x_sorted[a];
                  const double       ha    = h_sorted[a];
                  const unsigned int ia    = sorted[a];
                  for (unsigned int b = first; b < cell_start[nc + 1]; ++b)
                    {
                      // Contiguous, cell-sorted copies: the inner loop streams through memory.
                      const double      radius = half_support * (ha + h_sorted[b]) + skin;
                      const Vector<dim> r      = periodic ? periodicity.separation(xa, x_sorted[b]) :
                                                            Vector<dim>(x_sorted[b] - xa);
                      const double      r2     = r.norm_square();
                      buffer[count]            = {ia, sorted[b]};
                      count += (r2 < radius * radius) & (r2 > 0.0);
                    }
                }
            }
        }
      block_count[block] = count;
    });
    std::vector<std::size_t> offset(n_blocks + 1, 0);
    for (std::size_t b = 0; b < n_blocks; ++b)
      offset[b + 1] = offset[b] + block_count[b];
    pairs.resize(offset[n_blocks]);
    base::parallel_for(n_blocks, [&](const std::size_t b) {
      std::copy(block_pairs[b].begin(), block_pairs[b].begin() + block_count[b],
                pairs.begin() + offset[b]);
    }, 1);
  }

  template <int dim>
  std::vector<Pair> brute_force_pairs(const std::vector<Vector<dim>> &x,
                                      const std::vector<double> &     h,
                                      const double                    support_factor,
                                      const Periodicity<dim> &        periodicity)
  {
    std::vector<Pair> pairs;
    for (unsigned int i = 0; i < x.size(); ++i)
      for (unsigned int j = i + 1; j < x.size(); ++j)
        {
          const double radius = support_factor * 0.5 * (h[i] + h[j]);
          const double r2     = periodicity.separation(x[i], x[j]).norm_square();
          if (r2 < radius * radius && r2 > 0.0)
            pairs.push_back({i, j});
        }
    return pairs;
  }

  template class CellList<1>;
  template class CellList<2>;
  template class CellList<3>;
  template std::vector<Pair> brute_force_pairs<1>(const std::vector<Vector<1>> &,
                                                  const std::vector<double> &,
                                                  double,
                                                  const Periodicity<1> &);
  template std::vector<Pair> brute_force_pairs<2>(const std::vector<Vector<2>> &,
                                                  const std::vector<double> &,
                                                  double,
                                                  const Periodicity<2> &);
  template std::vector<Pair> brute_force_pairs<3>(const std::vector<Vector<3>> &,
                                                  const std::vector<double> &,
                                                  double,
                                                  const Periodicity<3> &);
} // namespace sphfem::sph
