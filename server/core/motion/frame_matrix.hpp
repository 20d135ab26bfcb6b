#pragma once
// A clip's joint angles, frame_count × dof_count (clip.hpp): a dense matrix that, unlike
// Eigen::MatrixXd, keeps its storage when it is resized within its capacity.  The target motions
// and connective actions a character bakes on the tick path (dissertation 3.4.2–3.4.3, 3.5) are
// rebuilt with a different frame count every time; with a MatrixXd each rebuild freed and
// allocated its angles (Eigen reallocates whenever rows × cols changes), so the tick path
// allocated once per transition.  Reserved for the longest motion a character can bake, this one
// never does.  Row-major: a frame's angles are contiguous, as the bakers write them.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace kinedyn {

class FrameMatrix {
 public:
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using View = Eigen::Map<Matrix>;
  using ConstView = Eigen::Map<const Matrix>;

  FrameMatrix() = default;
  FrameMatrix(int rows, int cols) { resize(rows, cols); }
  explicit FrameMatrix(const Eigen::MatrixXd& m) { *this = m; }
  FrameMatrix& operator=(const Eigen::MatrixXd& m) {
    resize(static_cast<int>(m.rows()), static_cast<int>(m.cols()));
    view() = m;
    return *this;
  }

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  /// Sizes it; the values are unspecified afterwards (as Eigen's resize).  No allocation while
  /// rows × cols stays within the capacity.
  void resize(int rows, int cols) {
    data_.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
    rows_ = rows;
    cols_ = cols;
  }
  /// Room for `rows` frames of `cols` angles.
  void reserve(int rows, int cols) {
    data_.reserve(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  }
  std::size_t capacity() const { return data_.capacity(); }

  double& operator()(int r, int c) { return data_[static_cast<std::size_t>(r) * cols_ + c]; }
  double operator()(int r, int c) const { return data_[static_cast<std::size_t>(r) * cols_ + c]; }

  View view() { return View(data_.data(), rows_, cols_); }
  ConstView view() const { return ConstView(data_.data(), rows_, cols_); }
  /// Frame r (a row view, valid until the next resize).
  auto row(int r) { return view().row(r); }
  auto row(int r) const { return view().row(r); }
  auto col(int c) { return view().col(c); }
  auto col(int c) const { return view().col(c); }
  Eigen::MatrixXd to_matrix() const { return view(); }

  bool allFinite() const { return view().allFinite(); }
  bool operator==(const FrameMatrix& o) const {
    return rows_ == o.rows_ && cols_ == o.cols_ && data_ == o.data_;
  }

 private:
  std::vector<double> data_;
  int rows_ = 0, cols_ = 0;
};

}  // namespace kinedyn
