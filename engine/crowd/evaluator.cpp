// Evaluator: one instance, random access (niff2/engine.hpp). Baseline TU.
#include <stdexcept>
#include <string>
#include <vector>

#include "crowd/palette.hpp"
#include "crowd/playback.hpp"
#include "niff2/engine.hpp"

namespace niff2 {

namespace crowd {

struct EvaluatorData {
  std::shared_ptr<const CompiledClip> clip;
  const simd::Implementation* kernels = nullptr;  // the ISA of EvaluatorOptions::isa
  WorldLayout world_layout = WorldLayout::kColumnMajor4x4;
  std::vector<std::int32_t> cursors;
  std::vector<double> frames;
  ScratchData scratch;
  kernels::FloatBuffer rest_inverse;  // EvaluatorOptions::palette_rest_frame's (palette.hpp)
};

}  // namespace crowd

Evaluator::Evaluator(std::shared_ptr<const CompiledClip> clip, EvaluatorOptions options)
    : data_(std::make_unique<crowd::EvaluatorData>()) {
  if (!clip) throw std::invalid_argument("Evaluator: no clip");
  crowd::EvaluatorData& d = *data_;
  d.kernels = &simd::select_implementation(options.isa);
  d.world_layout = options.world_layout;
  d.clip = std::move(clip);
  const compiler::ClipData& c = compiler::ClipAccess::data(*d.clip);
  d.cursors.resize(c.layout->total_tracks());
  crowd::reset_cursors(c, d.cursors.data());
  d.frames.resize(c.layout->file_count);
  d.scratch.ensure(*c.layout);
  if (options.palette_rest_frame)
    d.rest_inverse = crowd::rest_inverse(c, *options.palette_rest_frame, *d.kernels, "Evaluator");
}

Evaluator::~Evaluator() = default;
Evaluator::Evaluator(Evaluator&&) noexcept = default;
Evaluator& Evaluator::operator=(Evaluator&&) noexcept = default;

std::size_t Evaluator::world_floats() const {
  return data_->clip->node_count() * world_floats_per_node(data_->world_layout);
}

void Evaluator::evaluate(double frame, std::span<float> world) {
  for (double& f : data_->frames) f = frame;
  evaluate(std::span<const double>(data_->frames), world);
}

void Evaluator::evaluate_looped(double frame, std::span<float> world) {
  for (std::size_t f = 0; f < data_->frames.size(); ++f)
    data_->frames[f] = wrap_time(frame, data_->clip->range(f));
  evaluate(std::span<const double>(data_->frames), world);
}

void Evaluator::evaluate(std::span<const double> file_frames, std::span<float> world) {
  crowd::EvaluatorData& d = *data_;
  const compiler::ClipData& c = compiler::ClipAccess::data(*d.clip);
  if (file_frames.size() != c.layout->file_count)
    throw std::invalid_argument("Evaluator::evaluate: one frame per file expected");
  if (world.size() < world_floats())
    throw std::invalid_argument("Evaluator::evaluate: world span too small");
  if (c.layout->node_count == 0) return;
  crowd::LaneJob job;
  job.layer[0] = {&c, d.cursors.data(), file_frames.data()};
  job.world = world.data();
  job.rest_inverse = d.rest_inverse.empty() ? nullptr : d.rest_inverse.data();
  crowd::evaluate_block(*c.layout, &job, 1, d.scratch, *d.kernels, {false, d.world_layout});
}

}  // namespace niff2
