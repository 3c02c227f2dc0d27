/* so3.h -- small inline SO(3) toolbox (row-major 3x3 double arrays).
 *
 * hat/vee, exp (Rodrigues), log with a Taylor branch near 0 and an axis-from-
 * symmetric-part branch near pi, the inverse right Jacobian, quaternion <-> R.
 *
 * Conventions
 *   log: theta = atan2(|vee(R - R^T)|/2, (tr R - 1)/2) in [0, pi]  (= arccos of
 *     the clamped cosine, but accurate to rounding at both ends, where arccos
 *     loses half the digits; same as geosmc.lie.so3.SO3.angle).
 *     theta < 1e-3 : x = vee(R - R^T)/2 * (1 + theta^2/6 + 7 theta^4/360)
 *     tr R < -1 + 1e-6 (theta near pi): axis a from the column of largest
 *       diagonal of B = ((R+R^T)/2 - cos(theta) I)/(1 - cos(theta)) = a a^T,
 *       sign chosen so that a . vee(R - R^T) >= 0; if |vee(R - R^T)|/2 < 1e-15
 *       (the singular set theta = pi, up to rounding) the sign is chosen so
 *       that the largest-magnitude component of a is positive.
 *     otherwise     : x = vee(R - R^T)/2 * theta / sin(theta)
 *   Jr^{-1}(x) = I + 1/2 hat(x) + c(theta) hat(x)^2 with
 *     c = 1/theta^2 - (1 + cos theta)/(2 theta sin theta)
 *       = 1/theta^2 - cot(theta/2)/(2 theta)   (form used: finite at theta=pi,
 *         where c = 1/pi^2; it is singular only at theta = 2 pi),
 *     Taylor 1/12 + theta^2/720 + theta^4/30240 for theta < 0.03.
 *   Quaternions are scalar first (w, x, y, z); R(q) maps body to inertial.
 */
#ifndef GEOSMC_SO3_H
#define GEOSMC_SO3_H
#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static inline void so3_hat(const double w[3], double W[9]) {
    W[0] = 0.0;   W[1] = -w[2]; W[2] = w[1];
    W[3] = w[2];  W[4] = 0.0;   W[5] = -w[0];
    W[6] = -w[1]; W[7] = w[0];  W[8] = 0.0;
}
static inline void so3_vee(const double W[9], double w[3]) {
    w[0] = W[7]; w[1] = W[2]; w[2] = W[3];
}
static inline double v3_dot(const double a[3], const double b[3]) { return a[0]*b[0] + a[1]*b[1] + a[2]*b[2]; }
static inline double v3_norm(const double a[3]) { return sqrt(v3_dot(a, a)); }
static inline void v3_cross(const double a[3], const double b[3], double c[3]) {
    double c0 = a[1]*b[2] - a[2]*b[1], c1 = a[2]*b[0] - a[0]*b[2], c2 = a[0]*b[1] - a[1]*b[0];
    c[0] = c0; c[1] = c1; c[2] = c2;
}
/* y = A x (A row-major 3x3) */
static inline void m3_mul_v(const double A[9], const double x[3], double y[3]) {
    double y0 = A[0]*x[0] + A[1]*x[1] + A[2]*x[2];
    double y1 = A[3]*x[0] + A[4]*x[1] + A[5]*x[2];
    double y2 = A[6]*x[0] + A[7]*x[1] + A[8]*x[2];
    y[0] = y0; y[1] = y1; y[2] = y2;
}
/* y = A^T x */
static inline void m3t_mul_v(const double A[9], const double x[3], double y[3]) {
    double y0 = A[0]*x[0] + A[3]*x[1] + A[6]*x[2];
    double y1 = A[1]*x[0] + A[4]*x[1] + A[7]*x[2];
    double y2 = A[2]*x[0] + A[5]*x[1] + A[8]*x[2];
    y[0] = y0; y[1] = y1; y[2] = y2;
}
/* C = A B */
static inline void m3_mul(const double A[9], const double B[9], double C[9]) {
    double T[9];
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            T[3*i+j] = A[3*i]*B[j] + A[3*i+1]*B[3+j] + A[3*i+2]*B[6+j];
    for (i = 0; i < 9; i++) C[i] = T[i];
}
/* C = A^T B */
static inline void m3t_mul(const double A[9], const double B[9], double C[9]) {
    double T[9];
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++)
            T[3*i+j] = A[i]*B[j] + A[3+i]*B[3+j] + A[6+i]*B[6+j];
    for (i = 0; i < 9; i++) C[i] = T[i];
}
static inline void m3_transpose(const double A[9], double T[9]) {
    int i, j;
    double B[9];
    for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) B[3*j+i] = A[3*i+j];
    for (i = 0; i < 9; i++) T[i] = B[i];
}
static inline double m3_det(const double A[9]) {
    return A[0]*(A[4]*A[8] - A[5]*A[7]) - A[1]*(A[3]*A[8] - A[5]*A[6]) + A[2]*(A[3]*A[7] - A[4]*A[6]);
}
/* inverse of a 3x3 matrix; returns 0 on success */
static inline int m3_inv(const double A[9], double B[9]) {
    double d = m3_det(A), T[9];
    int i;
    if (d == 0.0 || !isfinite(d)) return -1;
    T[0] = (A[4]*A[8] - A[5]*A[7]) / d; T[1] = (A[2]*A[7] - A[1]*A[8]) / d; T[2] = (A[1]*A[5] - A[2]*A[4]) / d;
    T[3] = (A[5]*A[6] - A[3]*A[8]) / d; T[4] = (A[0]*A[8] - A[2]*A[6]) / d; T[5] = (A[2]*A[3] - A[0]*A[5]) / d;
    T[6] = (A[3]*A[7] - A[4]*A[6]) / d; T[7] = (A[1]*A[6] - A[0]*A[7]) / d; T[8] = (A[0]*A[4] - A[1]*A[3]) / d;
    for (i = 0; i < 9; i++) B[i] = T[i];
    return 0;
}
/* Cholesky test of a symmetric 3x3 matrix: returns 1 if positive definite */
static inline int m3_is_spd_cholesky(const double A[9]) {
    double l00, l10, l20, l11, l21, l22, s;
    if (!(A[0] > 0.0)) return 0;
    l00 = sqrt(A[0]);
    l10 = A[3] / l00; l20 = A[6] / l00;
    s = A[4] - l10*l10; if (!(s > 0.0)) return 0;
    l11 = sqrt(s);
    l21 = (A[7] - l20*l10) / l11;
    s = A[8] - l20*l20 - l21*l21; if (!(s > 0.0)) return 0;
    l22 = sqrt(s);
    return isfinite(l22);
}

/* exp: R = I + sin(t)/t hat(x) + (1-cos t)/t^2 hat(x)^2 */
static inline void so3_exp(const double x[3], double R[9]) {
    double t = v3_norm(x), a, b, W[9], W2[9];
    int i;
    if (t < 1e-4) {
        double t2 = t*t;
        a = 1.0 - t2/6.0 + t2*t2/120.0;
        b = 0.5 - t2/24.0 + t2*t2/720.0;
    } else {
        a = sin(t) / t;
        b = (1.0 - cos(t)) / (t*t);
    }
    so3_hat(x, W);
    m3_mul(W, W, W2);
    for (i = 0; i < 9; i++) R[i] = a*W[i] + b*W2[i];
    R[0] += 1.0; R[4] += 1.0; R[8] += 1.0;
}

/* log: x = log(R)^vee, |x| = theta in [0, pi]; see conventions above */
static inline void so3_log(const double R[9], double x[3]) {
    double tr = R[0] + R[4] + R[8];
    double c = 0.5 * (tr - 1.0), th;
    double v[3];
    v[0] = 0.5 * (R[7] - R[5]);
    v[1] = 0.5 * (R[2] - R[6]);
    v[2] = 0.5 * (R[3] - R[1]);   /* = sin(theta) a */
    th = atan2(v3_norm(v), c);
    if (c > 1.0) c = 1.0;
    if (c < -1.0) c = -1.0;
    if (th < 1e-3) {
        double t2 = th*th, f = 1.0 + t2/6.0 + 7.0*t2*t2/360.0;
        x[0] = v[0]*f; x[1] = v[1]*f; x[2] = v[2]*f;
    } else if (tr < -1.0 + 1e-6) {
        double B[9], a[3], n;
        int i, k = 0;
        double omc = 1.0 - c;   /* in [2 - 1e-6/2, 2] */
        for (i = 0; i < 3; i++) {
            int j;
            for (j = 0; j < 3; j++) B[3*i+j] = 0.5*(R[3*i+j] + R[3*j+i]) / omc;
            B[4*i] -= c / omc;
        }
        if (B[4] > B[3*k+k]) k = 1;
        if (B[8] > B[3*k+k]) k = 2;
        a[0] = B[k]; a[1] = B[3+k]; a[2] = B[6+k];
        n = v3_norm(a);
        a[0] /= n; a[1] /= n; a[2] /= n;
        if (v3_norm(v) >= 1e-15) {
            if (v3_dot(a, v) < 0.0) { a[0] = -a[0]; a[1] = -a[1]; a[2] = -a[2]; }
        } else {
            int m = 0;
            if (fabs(a[1]) > fabs(a[m])) m = 1;
            if (fabs(a[2]) > fabs(a[m])) m = 2;
            if (a[m] < 0.0) { a[0] = -a[0]; a[1] = -a[1]; a[2] = -a[2]; }
        }
        x[0] = th*a[0]; x[1] = th*a[1]; x[2] = th*a[2];
    } else {
        double f = th / sin(th);
        x[0] = v[0]*f; x[1] = v[1]*f; x[2] = v[2]*f;
    }
}

/* inverse right Jacobian Jr^{-1}(x) (row-major) */
static inline void so3_jr_inv(const double x[3], double Jinv[9]) {
    double th = v3_norm(x), cf, W[9], W2[9];
    int i;
    if (th < 0.03) {
        double t2 = th*th;
        cf = 1.0/12.0 + t2/720.0 + t2*t2/30240.0;
    } else {
        cf = 1.0/(th*th) - cos(0.5*th) / (2.0*th*sin(0.5*th));
    }
    so3_hat(x, W);
    m3_mul(W, W, W2);
    for (i = 0; i < 9; i++) Jinv[i] = 0.5*W[i] + cf*W2[i];
    Jinv[0] += 1.0; Jinv[4] += 1.0; Jinv[8] += 1.0;
}

/* quaternion (w,x,y,z), assumed unit -> rotation matrix */
static inline void quat_to_R(const double q[4], double R[9]) {
    double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = 1.0 - 2.0*(y*y + z*z); R[1] = 2.0*(x*y - w*z);       R[2] = 2.0*(x*z + w*y);
    R[3] = 2.0*(x*y + w*z);       R[4] = 1.0 - 2.0*(x*x + z*z); R[5] = 2.0*(y*z - w*x);
    R[6] = 2.0*(x*z - w*y);       R[7] = 2.0*(y*z + w*x);       R[8] = 1.0 - 2.0*(x*x + y*y);
}

/* rotation matrix -> unit quaternion with w >= 0 (Shepperd's method) */
static inline void R_to_quat(const double R[9], double q[4]) {
    double tr = R[0] + R[4] + R[8], s, n;
    if (tr >= R[0] && tr >= R[4] && tr >= R[8]) {
        s = 2.0*sqrt(1.0 + tr);
        q[0] = 0.25*s; q[1] = (R[7] - R[5])/s; q[2] = (R[2] - R[6])/s; q[3] = (R[3] - R[1])/s;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        s = 2.0*sqrt(1.0 + R[0] - R[4] - R[8]);
        q[0] = (R[7] - R[5])/s; q[1] = 0.25*s; q[2] = (R[1] + R[3])/s; q[3] = (R[2] + R[6])/s;
    } else if (R[4] >= R[8]) {
        s = 2.0*sqrt(1.0 + R[4] - R[0] - R[8]);
        q[0] = (R[2] - R[6])/s; q[1] = (R[1] + R[3])/s; q[2] = 0.25*s; q[3] = (R[5] + R[7])/s;
    } else {
        s = 2.0*sqrt(1.0 + R[8] - R[0] - R[4]);
        q[0] = (R[3] - R[1])/s; q[1] = (R[2] + R[6])/s; q[2] = (R[5] + R[7])/s; q[3] = 0.25*s;
    }
    if (q[0] < 0.0) { q[0] = -q[0]; q[1] = -q[1]; q[2] = -q[2]; q[3] = -q[3]; }
    n = sqrt(q[0]*q[0] + q[1]*q[1] + q[2]*q[2] + q[3]*q[3]);
    q[0] /= n; q[1] /= n; q[2] /= n; q[3] /= n;
}

/* q_dot = 1/2 q (x) (0, w) (body angular velocity w) */
static inline void quat_kinematics(const double q[4], const double w[3], double dq[4]) {
    dq[0] = -0.5*(q[1]*w[0] + q[2]*w[1] + q[3]*w[2]);
    dq[1] =  0.5*(q[0]*w[0] + q[2]*w[2] - q[3]*w[1]);
    dq[2] =  0.5*(q[0]*w[1] + q[3]*w[0] - q[1]*w[2]);
    dq[3] =  0.5*(q[0]*w[2] + q[1]*w[1] - q[2]*w[0]);
}

/* max_ij |(R^T R - I)_ij| */
static inline double so3_orth_error(const double R[9]) {
    double T[9], e = 0.0;
    int i;
    m3t_mul(R, R, T);
    T[0] -= 1.0; T[4] -= 1.0; T[8] -= 1.0;
    for (i = 0; i < 9; i++) if (fabs(T[i]) > e || isnan(T[i])) e = isnan(T[i]) ? INFINITY : fabs(T[i]);
    return e;
}
#endif
