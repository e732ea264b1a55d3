#include "cubist/iteration_fields.h"

namespace cubist {

namespace {
using Kind = IterationField::Kind;
using R = const IterationRecord&;
constexpr IterationField kFields[] = {
    {"iteration", Kind::integer, "%d", [](R r) { return double(r.iteration); }},
    {"level", Kind::integer, "%d", [](R r) { return double(r.level); }},
    {"accelerated", Kind::boolean, "%d", [](R r) { return r.accelerated ? 1.0 : 0.0; }},
    {"rejected", Kind::boolean, "%d", [](R r) { return r.rejected ? 1.0 : 0.0; }},
    {"energy", Kind::real, "%.12g", [](R r) { return r.energy; }},
    {"arap", Kind::real, "%.12g", [](R r) { return r.arap; }},
    {"l1", Kind::real, "%.12g", [](R r) { return r.style_term; }},
    {"reldV", Kind::real, "%.9g", [](R r) { return r.reldV; }},
    {"energy_change", Kind::real, "%.9g", [](R r) { return r.energy_change; }},
    {"admm_mean", Kind::real, "%.6g", [](R r) { return r.admm_mean; }},
    {"admm_max", Kind::integer, "%d", [](R r) { return double(r.admm_max); }},
    {"admm_capped", Kind::integer, "%d", [](R r) { return double(r.admm_capped); }},
    {"primal_mean", Kind::real, "%.6g", [](R r) { return r.primal_mean; }},
    {"primal_max", Kind::real, "%.6g", [](R r) { return r.primal_max; }},
    {"dual_mean", Kind::real, "%.6g", [](R r) { return r.dual_mean; }},
    {"dual_max", Kind::real, "%.6g", [](R r) { return r.dual_max; }},
    {"local_ms", Kind::real, "%.4f", [](R r) { return r.local_ms; }},
    {"transfer_ms", Kind::real, "%.4f", [](R r) { return r.transfer_ms; }},
    {"global_ms", Kind::real, "%.4f", [](R r) { return r.global_ms; }},
};
}  // namespace

std::span<const IterationField> iteration_fields() { return kFields; }

}  // namespace cubist
