#include "fem/modal.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <csignal>
#include <exception>
#include <limits>
#include <numbers>
#include <thread>
#include <vector>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/interrupt.hpp"

namespace railcosim::fem {

double ModalBasis::highest_hz() const {
    return omega_rad_s.size() > 0 ? omega_rad_s[omega_rad_s.size() - 1] / (2.0 * std::numbers::pi) : 0.0;
}

namespace {

double cpu_now_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// (K − σM)⁻¹ for the shift-invert Lanczos: a simplicial LDLᵀ without pivoting (Eigen's; AMD
// ordering). K − σM is indefinite for σ inside the spectrum, which LDLᵀ factorises as long as no
// pivot vanishes; the symbolic analysis is done once (the pattern of K − σM does not depend on σ).
// (CHOLMOD's supernodal factorisation is LLᵀ only, which an indefinite K − σM does not have; its
// simplicial LDLᵀ is the same algorithm as this one.)
class ShiftInvert {
public:
    using Scalar = double;
    ShiftInvert(const SparseMatrix& K, const SparseMatrix& M) : K_(K), M_(M) {
        SparseMatrix A = K_ - M_;  // the pattern of K − σM for every σ
        ldlt_.analyzePattern(A);
    }
    Eigen::Index rows() const { return K_.rows(); }
    Eigen::Index cols() const { return K_.cols(); }
    void set_shift(double sigma) {
        A_ = K_ - sigma * M_;
        ldlt_.factorize(A_);
        if (ldlt_.info() != Eigen::Success)
            throw NumericalError(fmt::format("modes: K − σM could not be factorised at σ = {:g} rad²/s² (a zero pivot)", sigma));
        ++factorisations;
    }
    // Negative pivots of the last factorisation: eigenvalues below σ (Sylvester's law of inertia).
    long negative_pivots() const { return static_cast<long>((ldlt_.vectorD().array() < 0.0).count()); }
    void perform_op(const double* x_in, double* y_out) const {
        Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
        Eigen::Map<Eigen::VectorXd> y(y_out, rows());
        y = ldlt_.solve(x);
    }
    void solve(const Eigen::VectorXd& x, Eigen::VectorXd& y) const { y = ldlt_.solve(x); }
    // Y = (K − σM)⁻¹ X for the b columns of X at once: the factor is read once for all of them
    // (Eigen's solve with a matrix takes the columns one by one, each a pass over L). The same
    // steps as SimplicialLDLT::_solve_impl (P, L, D, Lᵀ, P⁻¹), on a row-major copy so that the b
    // values of a row are contiguous. work: n·b doubles.
    void solve_block(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& Y, std::vector<double>& work) const {
        const Eigen::Index b = X.cols();
        Y.resize(X.rows(), b);
        switch (b) {
            case 1: solve_block_fixed<1>(X, Y, work); return;
            case 2: solve_block_fixed<2>(X, Y, work); return;
            case 3: solve_block_fixed<3>(X, Y, work); return;
            case 4: solve_block_fixed<4>(X, Y, work); return;
            case 6: solve_block_fixed<6>(X, Y, work); return;
            case 8: solve_block_fixed<8>(X, Y, work); return;
            default: throw NumericalError(fmt::format("modes: no block solve for {} vectors", b));
        }
    }
    long factorisations = 0;

private:
    template <int B>
    void solve_block_fixed(const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::MatrixXd& Y, std::vector<double>& work) const {
        const SparseMatrix& L = ldlt_.matrixL().nestedExpression();  // strictly lower, unit diagonal implied
        const int* Lp = L.outerIndexPtr();
        const int* Li = L.innerIndexPtr();
        const double* Lx = L.valuePtr();
        const Eigen::VectorXd& d_diag = ldlt_.vectorD();  // returned by value: bound here, not dangling
        const double* D = d_diag.data();
        const int* perm = ldlt_.permutationP().indices().data();  // (P x)[perm[i]] = x[i]
        const Eigen::Index n = X.rows();
        work.resize(static_cast<std::size_t>(n * B));
        double* y = work.data();
        for (Eigen::Index i = 0; i < n; ++i)
            for (int c = 0; c < B; ++c) y[perm[i] * B + c] = X(i, c);
        for (Eigen::Index j = 0; j < n; ++j) {  // L y = P x, column by column
            const double* yj = y + j * B;
            for (int p = Lp[j]; p < Lp[j + 1]; ++p) {
                double* yi = y + static_cast<Eigen::Index>(Li[p]) * B;
                for (int c = 0; c < B; ++c) yi[c] -= Lx[p] * yj[c];
            }
        }
        for (Eigen::Index j = 0; j < n; ++j) {  // × 1/D as Eigen's solve does (the same bits with b = 1)
            const double inv = 1.0 / D[j];
            for (int c = 0; c < B; ++c) y[j * B + c] *= inv;
        }
        for (Eigen::Index j = n - 1; j >= 0; --j) {  // Lᵀ y = D⁻¹ L⁻¹ P x
            double* yj = y + j * B;
            for (int p = Lp[j]; p < Lp[j + 1]; ++p) {
                const double* yi = y + static_cast<Eigen::Index>(Li[p]) * B;
                for (int c = 0; c < B; ++c) yj[c] -= Lx[p] * yi[c];
            }
        }
        for (Eigen::Index i = 0; i < n; ++i)
            for (int c = 0; c < B; ++c) Y(i, c) = y[perm[i] * B + c];
    }
    const SparseMatrix& K_;
    const SparseMatrix& M_;
    SparseMatrix A_;
    Eigen::SimplicialLDLT<SparseMatrix, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
};

struct Window { double lo, hi; long count; };

// What one window gives: its modes (ascending), the operator products it took, and how.
struct WindowModes {
    Eigen::VectorXd lambda;
    Eigen::MatrixXd vectors;  // n × count, M-normalised
    long operations = 0;
    bool fallback = false;    // the Lanczos below did not converge in its steps: Spectra's restarted one did
    int residual_retries = 0; // times the window's Ritz values had converged but a mode's residual had not
    int refined = 0;          // modes refined by one residual-form inverse iteration
    long reorthogonalisations = 0;  // Lanczos steps re-orthogonalised against the whole basis
};

// The stop flag polled by the windows: a SIGINT/SIGTERM (core/interrupt.hpp), or another worker's
// failure (no point finishing the other windows).
struct StopPoll {
    std::atomic<bool>& abort;
    void operator()() const {
        if (const int sig = stop_signal()) throw Interrupted(sig, fmt::format("interrupted by {} while computing the modes; nothing was run",
                                                                               sig == SIGINT ? "SIGINT" : "SIGTERM"));
        if (abort.load(std::memory_order_relaxed)) throw NumericalError("modes: stopped (another window failed)");
    }
};

// A deterministic start vector for window k (splitmix64 on k: the same in every run and on every
// thread, whatever the order the windows are done in).
void start_vector(long k, Eigen::VectorXd& r) {
    std::uint64_t s = 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(k + 1);
    for (Eigen::Index i = 0; i < r.size(); ++i) {
        std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        z ^= z >> 31;
        r[i] = static_cast<double>(z >> 11) * 0x1.0p-53 - 0.5;
    }
}

// Per-worker storage reused from window to window (no allocation per Lanczos step).
struct LanczosWork {
    Eigen::MatrixXd Q;  // n × vectors: the M-orthonormal Lanczos blocks
    Eigen::MatrixXd P;  // M Q: the re-orthogonalisation's Qᵀ M W is Pᵀ W without an M product
    Eigen::MatrixXd T;  // the block tridiagonal projection, dense (its band only is non-zero)
    Eigen::MatrixXd W, Z, H;
    std::vector<double> solve_work;
    Eigen::VectorXd r, mr;
    std::vector<double> om_prev, om_cur, om_next;  // partial re-orthogonalisation's estimates
    Eigen::MatrixXd KY, MY;                        // K and M times the window's Ritz vectors
};

// M-orthonormalises the block W (Z = M W) in place: W = Q R with Qᵀ M Q = I, R upper
// triangular, P = M Q written to Z. Gram–Schmidt column by column, each column projected twice
// ("twice is enough", Parlett §6.9) and Z updated with W, so that no M product is needed.
// Cholesky QR would not do: the first block's columns (A Q₀) all lean towards the eigenvectors
// nearest σ, κ(W) reaches 1e8 and WᵀMW is not numerically positive definite. False if a column
// loses all but 1e-13 of its norm (W rank deficient: a breakdown, an invariant subspace).
bool m_orthonormalise(Eigen::MatrixXd& W, Eigen::MatrixXd& Z, Eigen::MatrixXd& R) {
    const Eigen::Index b = W.cols();
    R.setZero(b, b);
    for (Eigen::Index c = 0; c < b; ++c) {
        const double before = std::sqrt(std::max(W.col(c).dot(Z.col(c)), 0.0));
        for (int pass = 0; pass < 2; ++pass)
            for (Eigen::Index d = 0; d < c; ++d) {
                const double r = Z.col(d).dot(W.col(c));  // q_dᵀ M w_c
                W.col(c) -= r * W.col(d);
                Z.col(c) -= r * Z.col(d);
                R(d, c) += r;
            }
        const double norm = std::sqrt(std::max(W.col(c).dot(Z.col(c)), 0.0));
        if (!(norm > 1e-13 * before)) return false;
        W.col(c) /= norm;
        Z.col(c) /= norm;
        R(c, c) = norm;
    }
    return true;
}

// The window's modes by block Lanczos on A = (K − σM)⁻¹M in the M inner product, σ the window's
// centre, b vectors per block (Grimes, Lewis & Simon, A shifted block Lanczos algorithm for
// solving sparse symmetric generalized eigenproblems, SIAM J. Matrix Anal. Appl. 15, 1994; b = 1
// is the ordinary Lanczos of Parlett, The Symmetric Eigenvalue Problem, §13, in the shift-invert
// form of Ericsson & Ruhe 1980), with full re-orthogonalisation and without restarts. A step is
// one block solve (the factor read once for the b vectors), two GEMMs against the blocks so far
// (classical Gram–Schmidt, the basis read once for b vectors: with b = 1 they were GEMVs, the
// memory-bound half of the time; a second pass only for a column that the first shrank by more
// than a tenth, "twice is enough", Parlett §6.9), one M product of the block and its M-QR (m_orthonormalise).
// A Q_j = Q_{j−1} R_jᵀ + Q_j A_j + Q_{j+1} R_{j+1}: T is block tridiagonal with A_j on its
// diagonal and R_{j+1} below it. Every 8 vectors or so T is solved; a Ritz pair (θ, Q s) has the
// residual ‖A y − θ y‖_M = ‖R_{j+1} s_last‖ (s_last: s's last block) and is converged when that is
// ≤ tol·|θ|/100 (Spectra's test, a hundred times tighter: below). The window is done when the
// converged Ritz values λ = σ + 1/θ inside it are as many as its Sturm count and each mode's
// residual in the original problem passes (else the run goes on: more vectors refine them).
// Returns false if that did not happen within max_vectors (the caller then uses Spectra).
// With `partial` (b = 1) the re-orthogonalisation is done only when Simon's ω-recurrence says the
// basis needs it, and the window's modes get a Rayleigh–Ritz step (docs/modal-solver.md "lanczos").
// [Long (≈ 240 lines): one Lanczos run's state — the basis, T, the ω rows, the Ritz checks and the
// window's convergence — lives across its steps and is read by every stage of a step; split into
// functions, each would take most of it by reference. The stages are marked by comments.]
bool lanczos_window(const ShiftInvert& op, const SparseMatrix& K, const SparseMatrix& M, const Window& win, long k, double tol,
                    int block, bool partial, long max_vectors, LanczosWork& ws, const StopPoll& poll, WindowModes& out) {
    const Eigen::Index n = M.rows();
    const Eigen::Index b = block;
    const double sigma = 0.5 * (win.lo + win.hi);
    const long max_blocks = std::max<long>(1, std::min<long>(max_vectors, n - b) / b);
    const Eigen::Index cols = (max_blocks + 1) * b;  // + 1 block: Q_{j+1} for the Ritz vectors' correction
    if (ws.Q.rows() != n || ws.Q.cols() < cols) {
        ws.Q.resize(n, cols);
        ws.P.resize(n, cols);
    }
    if (ws.T.rows() < cols) ws.T.resize(cols, cols);
    ws.T.setZero();
    ws.W.resize(n, b);
    ws.r.resize(n);
    for (Eigen::Index c = 0; c < b; ++c) {  // a start vector per column, fixed by the window and the column
        // Column c starts 2³² entries further along window k's sequence (seeds k and k + 1 are the
        // same sequence shifted by one entry: the columns must not be); column 0 is the single-vector start.
        start_vector(k + c * (1L << 32), ws.r);
        ws.W.col(c) = ws.r;
    }
    ws.Z.noalias() = M * ws.W;
    Eigen::MatrixXd R, Aj, Rprev;
    if (!m_orthonormalise(ws.W, ws.Z, R)) return false;
    ws.Q.leftCols(b) = ws.W;
    ws.P.leftCols(b) = ws.Z;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> tri;
    // The ω-recurrence's rows j − 1, j and j + 1 (partial re-orthogonalisation, b = 1), ‖T‖ so far.
    ws.om_prev.assign(static_cast<std::size_t>(cols + 1), 0.0);
    ws.om_cur.assign(static_cast<std::size_t>(cols + 1), 0.0);
    ws.om_next.assign(static_cast<std::size_t>(cols + 1), 0.0);
    std::vector<double>& om_prev = ws.om_prev;
    std::vector<double>& om_cur = ws.om_cur;
    std::vector<double>& om_next = ws.om_next;
    om_cur[0] = 1.0;
    bool force_next = false;
    double t_norm = 0.0, asymmetry = 0.0;  // ‖T‖ so far; the applied A's largest measured asymmetry
    const long check_every = std::max<long>(1, 8 / b);
    for (long j = 0; j < max_blocks; ++j) {
        if (j % std::max<long>(1, 16 / b) == 0) poll();
        const Eigen::Index at = j * b, steps = at + b;  // block j's first column; the vectors after this step
        op.solve_block(ws.P.middleCols(at, b), ws.W, ws.solve_work);  // W = (K − σM)⁻¹ M Q_j
        out.operations += b;
        Aj.noalias() = ws.P.middleCols(at, b).transpose() * ws.W;
        ws.W.noalias() -= ws.Q.middleCols(at, b) * Aj;
        if (j > 0) ws.W.noalias() -= ws.Q.middleCols(at - b, b) * Rprev.transpose();
        // Re-orthogonalisation in the M inner product against every vector so far: H = Qᵀ M W =
        // Pᵀ W, W ← W − Q H; a second pass if the first removed more than a tenth of a column (its M
        // norm before: ‖h‖² plus after, by Pythagoras). Every step with blocks; with b = 1 only when
        // the ω-recurrence below says the basis needs it (partial re-orthogonalisation).
        auto reorthogonalise = [&]() {
            for (int pass = 0; pass < 2; ++pass) {
                ws.H.noalias() = ws.P.leftCols(steps).transpose() * ws.W;
                ws.W.noalias() -= ws.Q.leftCols(steps) * ws.H;
                Aj += ws.H.bottomRows(b);
                ws.Z.noalias() = M * ws.W;
                bool again = false;
                for (Eigen::Index c = 0; c < b; ++c) {
                    const double h2 = ws.H.col(c).squaredNorm(), after = ws.W.col(c).dot(ws.Z.col(c));
                    again = again || h2 > 0.01 * (after + h2);
                }
                if (!again) break;
            }
            ++out.reorthogonalisations;
        };
        if (b == 1 && partial) {
            // Partial re-orthogonalisation (Simon, The Lanczos algorithm with partial
            // reorthogonalization, Math. Comp. 42, 1984): ω_{j+1,k} = q_{j+1}ᵀ M q_k is estimated by
            // the recurrence that the Lanczos relation gives it (Simon's eq. (3.3); Parlett §13.8),
            // β_{j+1} ω_{j+1,k} = β_{k+1} ω_{j,k+1} + (α_k − α_j) ω_{j,k} + β_k ω_{j,k−1} − β_j ω_{j−1,k},
            // plus a rounding term ε·0.3·(β_{k+1} + β_{j+1}) (Simon's, given here the sign of the sum
            // rather than a random one: deterministic, and the estimate only grows), ω_{j+1,j} =
            // ψ = ε √n ‖T‖ / β_{j+1}. The recurrence rests on A being M-self-adjoint; the applied A is
            // not quite (the LDLᵀ of the indefinite K − σM without pivoting is not backward stable,
            // its solve's error is far above ε), and that asymmetry drives the loss of orthogonality:
            // it is measured at every step as q_{j−1}ᵀ M (A q_j) − β_j (zero for a self-adjoint A;
            // the local pass below computes it) and its largest value so far replaces the rounding
            // term when larger (with ε alone the estimate fell short: 5 of 41 windows on EN 50318
            // below 30 Hz lost orthogonality, found ghost copies and went to Spectra). The new vector
            // is re-orthogonalised against the whole basis when max_k |ω_{j+1,k}| > η, and so is the next one (q_j, which built it, had lost as much);
            // the estimates are then reset to 1.5 ε. Semi-orthogonality (|ω| ≤ √ε) keeps T the
            // projection of A on span(Q) to working precision (Simon, Theorem 4; Parlett & Scott 1979
            // for the selective variant), so the Ritz values are those of full re-orthogonalisation,
            // but not the modes' residuals in the original problem, which K amplifies: on the small
            // catenary of tests/fem/test_modal.cpp η = √ε gave 3.7e-9 (full: 4.1e-10), η = 1e-10
            // 2.8e-9, η = ε^(3/4) 9.4e-10 with 987 of 1592 steps re-orthogonalised; hence ε^(3/4).
            // The window's Ritz vectors are M-orthonormalised by a Rayleigh–Ritz step below
            // (without it |ΦᵀMΦ − I| was 8.4e-9 there).
            // First a local pass against q_j and q_{j−1} (two dot products): the three-term
            // recurrence leaves them ε‖A‖/β from w, the level the recurrence assumes.
            const Eigen::Index from = std::max<Eigen::Index>(0, at - 1), cnt = at + 1 - from;
            ws.H.noalias() = ws.P.middleCols(from, cnt).transpose() * ws.W;
            ws.W.noalias() -= ws.Q.middleCols(from, cnt) * ws.H;
            Aj += ws.H.bottomRows(1);
            for (Eigen::Index r = 0; r < cnt; ++r) asymmetry = std::max(asymmetry, std::abs(ws.H(r, 0)));
            ws.Z.noalias() = M * ws.W;
            const double beta_next = std::sqrt(std::max(ws.W.col(0).dot(ws.Z.col(0)), 0.0));
            constexpr double eps = std::numeric_limits<double>::epsilon();
            const double alpha_j = Aj(0, 0);
            const double eta = std::pow(eps, 0.75);  // the threshold: ε^(3/4), not Simon's √ε (below)
            const auto beta = [&](Eigen::Index k) { return k == 0 ? 0.0 : (k == at + 1 ? beta_next : ws.T(k, k - 1)); };
            t_norm = std::max(t_norm, std::abs(alpha_j) + beta(at) + beta_next);
            double worst = 0.0;
            if (beta_next > 0.0) {
                for (Eigen::Index k = 0; k < at; ++k) {
                    double t = beta(k + 1) * om_cur[k + 1] + (ws.T(k, k) - alpha_j) * om_cur[k] - beta(at) * om_prev[k];
                    if (k > 0) t += beta(k) * om_cur[k - 1];
                    t += std::copysign(std::max(eps * 0.3 * (beta(k + 1) + beta_next), asymmetry), t);
                    om_next[k] = t / beta_next;
                    worst = std::max(worst, std::abs(om_next[k]));
                }
                om_next[at] = eps * std::sqrt(static_cast<double>(n)) * t_norm / beta_next;
                worst = std::max(worst, om_next[at]);
            }
            om_next[at + 1] = 1.0;
            if (force_next || worst > eta) {
                reorthogonalise();
                for (Eigen::Index k = 0; k <= at; ++k) om_next[k] = 1.5 * eps;
                force_next = !force_next;
            }
            std::swap(om_prev, om_cur);
            std::swap(om_cur, om_next);
        } else {
            reorthogonalise();
        }
        ws.T.block(at, at, b, b) = 0.5 * (Aj + Aj.transpose());
        // W = Q_{j+1} R; a breakdown (W rank deficient: an invariant subspace without the window's
        // modes, or near one) is left to Spectra's restarts.
        if (!m_orthonormalise(ws.W, ws.Z, R)) return false;
        const bool last = j + 1 == max_blocks;
        if (steps >= win.count + 8 && ((j + 1) % check_every == 0 || last)) {
            if (b == 1) {  // T tridiagonal: its own solver (the single-vector Lanczos's before the blocks)
                const Eigen::VectorXd d = ws.T.diagonal().head(steps), e = ws.T.diagonal(-1).head(steps - 1);
                tri.computeFromTridiagonal(d, e, Eigen::ComputeEigenvectors);
            } else {
                tri.compute(ws.T.topLeftCorner(steps, steps), Eigen::ComputeEigenvectors);
            }
            const Eigen::VectorXd& theta = tri.eigenvalues();
            const auto& S = tri.eigenvectors();
            std::vector<Eigen::Index> inside;
            long converged_inside = 0;
            for (Eigen::Index i = 0; i < theta.size(); ++i) {
                if (theta[i] == 0.0) continue;
                const double lambda = sigma + 1.0 / theta[i];
                if (lambda < win.lo || lambda >= win.hi) continue;
                inside.push_back(i);
                const double eps23 = 3.666852862501036e-11;  // ε^(2/3), Spectra's floor for |θ|
                // tol/100: Spectra stops when its nev values, the margin outside the window included,
                // have converged, so the window's own are converged further than tol; stopping with
                // them at tol gave ‖Kφ − ω²Mφ‖/‖Kφ‖ up to 1.4e-6 on EN 50318 below 60 Hz (2.6e-9
                // with Spectra).
                const double res = (R * S.col(i).tail(b)).norm();
                if (res <= 1e-2 * tol * std::max(eps23, std::abs(theta[i]))) ++converged_inside;
            }
            if (converged_inside == win.count && static_cast<long>(inside.size()) == win.count) {
                // θ ascending is λ descending on each side of σ: order by λ.
                std::sort(inside.begin(), inside.end(), [&](Eigen::Index x, Eigen::Index y) { return 1.0 / theta[x] < 1.0 / theta[y]; });
                // The Ritz vectors y = Q s, each with Ericsson & Ruhe's correction (The spectral
                // transformation Lanczos method, Math. Comp. 35, 1980, §3): x = A y / θ = y +
                // Q_{j+1} R s_last / θ, one inverse iteration for free, which removes the error's
                // high-frequency part that K amplifies (without it ‖Kφ − ω²Mφ‖/‖Kφ‖ reached 1.5e-7 on
                // the small catenary, against 2e-11 with it). One GEMM for the window.
                Eigen::MatrixXd Sx(steps + b, win.count);
                out.lambda.resize(win.count);
                ws.Q.middleCols(steps, b) = ws.W;
                for (long c = 0; c < win.count; ++c) {
                    const Eigen::Index i = inside[static_cast<std::size_t>(c)];
                    Sx.col(c).head(steps) = S.col(i);
                    Sx.col(c).tail(b) = R * S.col(i).tail(b) / theta[i];
                    out.lambda[c] = sigma + 1.0 / theta[i];
                }
                out.vectors.noalias() = ws.Q.leftCols(steps + b) * Sx;
                if (b == 1 && partial) {
                    // With a semi-orthogonal basis (|ω| ≤ √ε) the Ritz vectors Q s are M-orthogonal
                    // only to about √ε: a Rayleigh–Ritz step on their span in the original problem
                    // (Yᵀ K Y c = λ Yᵀ M Y c, count × count) makes them M-orthonormal to rounding
                    // and gives λ as their Rayleigh quotients. Two sparse products and three thin
                    // GEMMs per window.
                    ws.KY.noalias() = K * out.vectors;
                    ws.MY.noalias() = M * out.vectors;
                    Eigen::MatrixXd G = out.vectors.transpose() * ws.MY, Hk = out.vectors.transpose() * ws.KY;
                    G = 0.5 * (G + G.transpose()).eval();
                    Hk = 0.5 * (Hk + Hk.transpose()).eval();
                    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> rr(Hk, G);
                    if (rr.info() != Eigen::Success) return false;
                    ws.KY = out.vectors * rr.eigenvectors();
                    out.vectors.swap(ws.KY);
                    out.lambda = rr.eigenvalues();
                }
                // Each mode's residual in the original problem, ‖Kφ − λMφ‖/‖Kφ‖, must be ≤ 1e-8 (a
                // converged θ did not always give a good φ: one mode at 1.4e-6 on EN 50318 below
                // 60 Hz with the first stopping rule). Above it, one refinement in residual form:
                // φ ← φ − (K − σM)⁻¹ (Kφ − λMφ), the inverse iteration φ' = (λ − σ)(K − σM)⁻¹Mφ
                // written so that the solve only meets the small residual (the LDLᵀ without pivoting of
                // the indefinite K − σM is not backward stable: its error in the solve is what held
                // those residuals at 1e-8 whatever the number of Lanczos vectors), then λ its
                // Rayleigh quotient. Two sparse products per mode, a solve for a refined one; a mode
                // still above 1e-8: more Lanczos vectors.
                bool good = true;
                const int refined_before = out.refined;
                std::vector<char> refined_mode(static_cast<std::size_t>(win.count), 0);
                for (long c = 0; c < win.count && good; ++c) {
                    for (int refine = 0; refine < 2; ++refine) {
                        ws.r.noalias() = K * out.vectors.col(c);
                        ws.mr.noalias() = M * out.vectors.col(c);
                        if (refine > 0) out.lambda[c] = out.vectors.col(c).dot(ws.r) / out.vectors.col(c).dot(ws.mr);
                        const double kn = ws.r.norm();
                        ws.r -= out.lambda[c] * ws.mr;
                        good = ws.r.norm() <= 1e-8 * kn;
                        if (good || refine > 0) break;
                        op.solve(ws.r, ws.mr);
                        out.vectors.col(c) -= ws.mr;
                        refined_mode[static_cast<std::size_t>(c)] = 1;
                        ++out.refined;
                        ++out.operations;
                    }
                }
                if (good && out.refined > refined_before) {
                    // A refined mode is nearer its eigenvector than the Ritz vectors beside it, which
                    // were M-orthogonal to it before: projected against them (M-Gram–Schmidt, the
                    // caller M-normalises), so that ΦᵀMΦ stays I to the Ritz vectors' level.
                    const Eigen::MatrixXd MV = M * out.vectors;
                    for (long c = 0; c < win.count; ++c) {
                        if (!refined_mode[static_cast<std::size_t>(c)]) continue;
                        for (long d = 0; d < win.count; ++d)
                            if (d != c) out.vectors.col(c) -= MV.col(d).dot(out.vectors.col(c)) / MV.col(d).dot(out.vectors.col(d)) * out.vectors.col(d);
                    }
                }
                if (good) return true;
                ++out.residual_retries;
            }
        }
        if (last) return false;
        Rprev = R;
        ws.T.block(steps, at, b, b) = R;
        ws.T.block(at, steps, b, b) = R.transpose();
        ws.Q.middleCols(steps, b) = ws.W;
        ws.P.middleCols(steps, b) = ws.Z;
    }
    return false;
}

// The window by Spectra's implicitly restarted Lanczos (the method before 2026-12-25), for a
// window the Lanczos above did not finish: nev = count + a margin, doubled up to four times.
bool spectra_window(ShiftInvert& op, const SparseMatrix& M, const Window& w, double tol, WindowModes& out) {
    const long n = M.rows();
    const double sigma = 0.5 * (w.lo + w.hi);
    Spectra::SparseSymMatProd<double> mass(M);
    for (long margin = std::max(8L, w.count / 8); margin <= 4 * std::max(8L, w.count / 8); margin *= 2) {
        const long nev = std::min(w.count + margin, n - 2);
        const long ncv = std::min(n, std::max(2 * nev + 1, nev + 40));
        Spectra::SymGEigsShiftSolver<ShiftInvert, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert>
            eigs(op, mass, nev, ncv, sigma);
        eigs.init();
        eigs.compute(Spectra::SortRule::LargestMagn, 1000, tol, Spectra::SortRule::SmallestAlge);
        out.operations += eigs.num_operations();
        if (eigs.info() != Spectra::CompInfo::Successful) continue;
        const Eigen::VectorXd lambda = eigs.eigenvalues();
        std::vector<Eigen::Index> inside;
        for (Eigen::Index i = 0; i < lambda.size(); ++i)
            if (lambda[i] >= w.lo && lambda[i] < w.hi) inside.push_back(i);
        if (static_cast<long>(inside.size()) != w.count) continue;  // a mode missed: a larger margin
        const Eigen::MatrixXd vectors = eigs.eigenvectors();
        out.lambda.resize(w.count);
        out.vectors.resize(n, w.count);
        for (long c = 0; c < w.count; ++c) {
            out.lambda[c] = lambda[inside[static_cast<std::size_t>(c)]];
            out.vectors.col(c) = vectors.col(inside[static_cast<std::size_t>(c)]);
        }
        out.fallback = true;
        return true;
    }
    return false;
}

int threads_to_use(int requested) {
    if (requested > 0) return requested;
    if (const char* e = std::getenv("RAILCOSIM_MODE_THREADS"); e && *e) {
        char* end = nullptr;
        const long t = std::strtol(e, &end, 10);
        if (end && *end == '\0' && t >= 1 && t <= 64) return static_cast<int>(t);
        throw InputError("", 0, "RAILCOSIM_MODE_THREADS", fmt::format("'{}' is not a thread count from 1 to 64", e));
    }
    return 1;
}

}  // namespace

long eigenvalues_below(const FeSystem& sys, double lambda) {
    ShiftInvert op(sys.K, sys.M);
    op.set_shift(lambda);
    return op.negative_pivots();
}

// The windows' plan (Sturm counts), then the workers, each writing its windows' rows of Φᵀ.
ModalBasis compute_modes(const FeSystem& sys, const ModalOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = cpu_now_s();
    RAILCOSIM_CHECK(o.cutoff_hz > 0.0, "modes: the cut-off frequency must be positive");
    RAILCOSIM_CHECK(o.window_modes >= 8, "modes: at least 8 modes per window");
    RAILCOSIM_CHECK(o.block_size == 1 || o.block_size == 2 || o.block_size == 3 || o.block_size == 4 || o.block_size == 6 ||
                        o.block_size == 8, "modes: the Lanczos block size must be 1, 2, 3, 4, 6 or 8");
    const int threads = threads_to_use(o.threads);
    std::atomic<bool> abort{false};
    const StopPoll poll{abort};
    poll();
    const double two_pi = 2.0 * std::numbers::pi;
    const double lambda_cut = std::pow(two_pi * o.cutoff_hz, 2);
    ShiftInvert op(sys.K, sys.M);
    auto below = [&](double lambda) {
        poll();
        op.set_shift(lambda);
        return op.negative_pivots();
    };
    const long total = below(lambda_cut);
    const int n = sys.n;
    RAILCOSIM_CHECK(total < n, "modes: the cut-off frequency is above the highest mode of the model");

    // Windows equal in frequency (the modes of tensioned wires are nearly evenly spaced in f), then
    // any window holding more than twice the target split in two, by its Sturm counts.
    const long n_windows = std::max(1L, (total + o.window_modes - 1) / o.window_modes);
    std::vector<Window> todo, windows;
    long below_lo = 0;  // K is positive definite: no eigenvalue below 0
    for (long k = 0; k < n_windows; ++k) {
        const double f_hi = o.cutoff_hz * static_cast<double>(k + 1) / static_cast<double>(n_windows);
        const double lo = k == 0 ? 0.0 : std::pow(two_pi * o.cutoff_hz * static_cast<double>(k) / static_cast<double>(n_windows), 2);
        const double hi = std::pow(two_pi * f_hi, 2);
        const long below_hi = k + 1 == n_windows ? total : below(hi);
        todo.push_back({lo, hi, below_hi - below_lo});
        below_lo = below_hi;
    }
    while (!todo.empty()) {
        Window w = todo.back();
        todo.pop_back();
        if (w.count > 2L * o.window_modes && w.hi - w.lo > 1e-9 * w.hi) {
            const double mid = 0.5 * (w.lo + w.hi);
            const long c_lo = below(mid) - (w.lo == 0.0 ? 0 : below(w.lo));
            todo.push_back({mid, w.hi, w.count - c_lo});
            todo.push_back({w.lo, mid, c_lo});
        } else if (w.count > 0) {
            windows.push_back(w);
        }
    }
    std::sort(windows.begin(), windows.end(), [](const Window& a, const Window& b) { return a.lo < b.lo; });
    ModalBasis basis;
    basis.cutoff_hz = o.cutoff_hz;
    basis.sturm_factorisations = op.factorisations;
    basis.sturm_seconds = cpu_now_s() - cpu0;

    // The windows, independent of each other: each worker takes the next one, and each window's
    // result depends only on the window (its own factorisation, its own start vector), so the basis
    // is the same bit for bit with any number of threads.
    // Each window's modes go straight into their rows of Φᵀ (their offsets are the Sturm counts),
    // so that the basis is held once, not also as the windows' vectors.
    basis.phit.resize(total, n);
    basis.omega_rad_s.resize(total);
    std::vector<long> offset(windows.size() + 1, 0), operations(windows.size(), 0);
    std::vector<char> fallback(windows.size(), 0);
    std::vector<int> retries(windows.size(), 0), refined(windows.size(), 0);
    std::vector<long> reorthogonalised(windows.size(), 0);
    for (std::size_t k = 0; k < windows.size(); ++k) offset[k + 1] = offset[k] + windows[k].count;
    RAILCOSIM_CHECK(offset.back() == total, "modes: windows do not cover the band");
    std::atomic<std::size_t> next{0};
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
    auto worker = [&](int t) {
        try {
            ShiftInvert wop(sys.K, sys.M);
            LanczosWork ws;
            WindowModes f;
            Eigen::VectorXd Mphi(n);
            for (std::size_t k = next++; k < windows.size(); k = next++) {
                poll();
                const Window& w = windows[k];
                wop.set_shift(0.5 * (w.lo + w.hi));
                const long max_vectors = 3 * w.count + 80;
                f.operations = 0;
                f.fallback = false;
                f.residual_retries = 0;
                f.refined = 0;
                f.reorthogonalisations = 0;
                if (!(!o.spectra_restarted &&
                      lanczos_window(wop, sys.K, sys.M, w, static_cast<long>(k), o.tolerance, o.block_size,
                                     !o.full_reorthogonalisation, max_vectors, ws, poll, f)) &&
                    !spectra_window(wop, sys.M, w, o.tolerance, f))
                    throw NumericalError(fmt::format(
                        "modes: the window {:.3f}–{:.3f} Hz did not give its {} modes (Sturm count); Lanczos did not converge",
                        std::sqrt(w.lo) / two_pi, std::sqrt(w.hi) / two_pi, w.count));
                for (Eigen::Index c = 0; c < w.count; ++c) {
                    Mphi.noalias() = sys.M * f.vectors.col(c);
                    f.vectors.col(c) /= std::sqrt(f.vectors.col(c).dot(Mphi));  // M-normalised (the Ritz vectors are, to the tolerance)
                    basis.omega_rad_s[offset[k] + c] = std::sqrt(std::max(f.lambda[c], 0.0));
                }
                // Φᵀ's rows are m doubles apart: the window's modes transposed as one block.
                basis.phit.middleRows(offset[k], w.count) = f.vectors.transpose();
                operations[k] = f.operations;
                fallback[k] = f.fallback ? 1 : 0;
                retries[k] = f.residual_retries;
                refined[k] = f.refined;
                reorthogonalised[k] = f.reorthogonalisations;
            }
        } catch (...) {
            errors[static_cast<std::size_t>(t)] = std::current_exception();
            abort = true;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
    worker(0);
    for (std::thread& th : pool) th.join();
    for (const std::exception_ptr& e : errors)  // a signal first, then the first failure
        if (e) {
            try {
                std::rethrow_exception(e);
            } catch (const Interrupted&) {
                throw;
            } catch (...) {
            }
        }
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
    for (std::size_t k = 0; k < windows.size(); ++k) {
        basis.operations += operations[k];
        basis.fallback_windows += fallback[k];
        basis.residual_retries += retries[k];
        basis.refined_modes += refined[k];
        basis.reorthogonalisations += reorthogonalised[k];
    }
    basis.windows = static_cast<int>(windows.size());
    const long filled = offset.back();
    RAILCOSIM_CHECK(filled == total, "modes: windows do not cover the band");
    basis.threads = threads;
    basis.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return basis;
}

ModalCheck check_modes(const FeSystem& sys, const ModalBasis& b) {
    ModalCheck c;
    const Eigen::MatrixXd phi = b.phit.transpose();
    const Eigen::MatrixXd MPhi = sys.M * phi;
    const Eigen::MatrixXd KPhi = sys.K * phi;
    const Eigen::MatrixXd G = b.phit * MPhi;
    c.orthonormality = (G - Eigen::MatrixXd::Identity(G.rows(), G.cols())).cwiseAbs().maxCoeff();
    for (int i = 0; i < b.count(); ++i) {
        const double w2 = b.omega_rad_s[i] * b.omega_rad_s[i];
        c.residual = std::max(c.residual, (KPhi.col(i) - w2 * MPhi.col(i)).norm() / KPhi.col(i).norm());
    }
    return c;
}

}  // namespace railcosim::fem
