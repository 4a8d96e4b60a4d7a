#pragma once
// The particle frames of a run (docs/output.md): the VTK and HDF5 series the case asks for, the
// list of frames written, and a frame of the solver's state with its diagnostic fields.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/io/checkpoint.hpp"
#include "mlsph/io/hdf5_writer.hpp"
#include "mlsph/io/output_frame.hpp"
#include "mlsph/io/vtk_writer.hpp"
#include "mlsph/solver/simulation.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace mlsph::run_detail {

class FrameSeries {
public:
    explicit FrameSeries(const CaseSpec& spec) : spec_(spec) {}

    /// Opens the writers of spec.output.formats in dir. On a restart (resume) the frames written
    /// before the checkpoint stay in the series and must be there (CheckpointError naming
    /// `checkpoint` otherwise); later ones, of a run that went on after it, are overwritten as
    /// the restarted run writes them again.
    void open(const std::filesystem::path& dir, const OutputState* resume,
              const std::filesystem::path& checkpoint);
    void write(const OutputFrame& frame);

    const std::vector<double>& times() const { return times_; }
    double last_time() const { return last_time_; } ///< -1 before the first frame
    std::int64_t count() const { return static_cast<std::int64_t>(times_.size()); }

private:
    const CaseSpec& spec_;
    std::unique_ptr<VtkSeriesWriter> vtk_;
    std::unique_ptr<Hdf5SeriesWriter> h5_;
    std::vector<double> times_;
    double last_time_ = -1.0;
};

/// The frame of the solver's state now: the fields of spec.output.fields (walls with
/// output.write_walls), the solver's diagnostics "fallback" and "velocity_gradient" among them.
template <int Dim, class Kernel>
OutputFrame solver_frame(Simulation<Dim, Kernel>& sim, const CaseSpec& spec) {
    std::vector<std::string> base;
    bool want_fallback = false, want_grad = false;
    for (const auto& f : spec.output.fields) {
        if (f == "fallback")
            want_fallback = true;
        else if (f == "velocity_gradient")
            want_grad = true;
        else
            base.push_back(f);
    }
    const auto& ps = sim.particles();
    OutputFrame fr = make_frame(ps, sim.time(), sim.steps(), base, spec.output.write_walls);
    std::vector<std::size_t> sel;
    for (std::size_t i = 0; i < static_cast<std::size_t>(ps.size()); ++i)
        if (spec.output.write_walls || ps.kind[i] == ParticleKind::Fluid)
            sel.push_back(i);
    if (want_fallback) {
        const auto& fb = sim.shape_functions().fallback;
        std::vector<std::int32_t> v(sel.size(), 0);
        for (std::size_t k = 0; k < sel.size(); ++k)
            v[k] = fb.size() == static_cast<std::size_t>(ps.size()) ? fb[sel[k]] : 0;
        fr.add_int("mls_fallback", v);
    }
    if (want_grad) {
        std::vector<Real> div, vort, shear;
        sim.velocity_gradient_invariants(div, vort, shear);
        auto pick = [&](const std::vector<Real>& a) {
            std::vector<double> v(sel.size());
            for (std::size_t k = 0; k < sel.size(); ++k)
                v[k] = a[sel[k]];
            return v;
        };
        fr.add_scalar("velocity_divergence", pick(div));
        fr.add_scalar("vorticity", pick(vort));
        fr.add_scalar("shear_rate", pick(shear));
    }
    return fr;
}

} // namespace mlsph::run_detail
