/* cvt_integrate: serial reference centroid path (see cvt_integrate.h).
 *
 * What is computed, and exactly how (the OpenCL kernel follows the same
 * recipe, so the two agree to rounding):
 * - Cell i with vertices v_s .. v_{e-1} (CCW) and generator g is the fan of
 *   triangles T_k = (g, v_k, v_{k+1}), v_e = v_s.  Everything is done with
 *   a = v_k - g and b = v_{k+1} - g; a triangle's contribution is its signed
 *   area J/2, J = a x b, times the rule's weighted sum, so a fan triangle
 *   that rounding makes slightly negative still adds the right sign.  The
 *   first moments are accumulated relative to g and shifted back
 *   (mx = mx_rel + g.x * mass) once the cell is complete.
 * - Quadrature point k of T = (0, a, b) is l1[k] a + l2[k] b (l0 belongs to
 *   the apex g), and rho is evaluated at g + that point.
 * - The L-inf energy: max(|dx|, |dy|)^2 is dx^2 in the sectors |dx| >= |dy|
 *   and dy^2 in the others; the sector boundaries are the diagonals x = +-y
 *   through g, the fan's apex.  The edge a -> b crosses each diagonal line
 *   at most once, at t = u(a) / (u(a) - u(b)) where u(a) u(b) < 0 (u = x - y
 *   or x + y); cutting the edge at these t (in increasing order) gives up to
 *   three pieces (0, p, q), each inside one sector, integrated with the same
 *   rule on the branch that the direction p + q picks.  A triangle that no
 *   diagonal cuts reuses its own rho values.  mass, moments and e2 always
 *   come from the uncut fan triangles, so they do not depend on want_linf.
 * - Uniform rho skips quadrature: the closed forms for T = (0, a, b) are
 *   int 1 = J/2, int y = J (a + b) / 6, int x^2 = J (ax^2 + ax bx + bx^2) / 12.
 *
 * The rules are fully symmetric (orbits of the barycentric coordinates
 * under S3: the centroid, (a, a, 1-2a), (a, b, 1-a-b)) with positive weights
 * and interior points.  Their points and weights were obtained by solving the
 * moment equations of the S3-invariant polynomials e2^p e3^q (2p + 3q <= d)
 * for each orbit structure (random starts, Levenberg-Marquardt, then Newton
 * in 50-digit arithmetic) and are printed to 20 significant digits;
 * test_integrate checks every monomial of degree <= d.  The degree-7 rule
 * is one member of a one-parameter family (first orbit a = 0.059 fixed).
 * A requested degree without a rule of its own gets the next one up.
 *
 * Evaluation of a non-uniform rho: the triangles (and pieces) of many
 * cells are collected as "tasks" into one block of up to QB_POINTS
 * quadrature points, evaluated by cvt_density_eval in slices, checked
 * (finite and >= 0, else CVT_ERR_INPUT), reduced per task and then added
 * into the cells in task order (see the block section below).  Nothing is
 * allocated after cvt_moments_reserve; the block lives on the stack (about
 * 32 KB).
 */
#include "cvt_integrate.h"

#include <float.h>
#include <math.h>
#include <string.h>

/* ---- quadrature rules (barycentric triples, weights summing to 1) ---- */

/* degree 1, 1 point: the centroid */
static const double qp1[] = {
    3.3333333333333333333e-1, 3.3333333333333333333e-1, 3.3333333333333333333e-1,
};
static const double qw1[] = {
    1.0000000000000000000,
};
/* degree 2, 3 points: 1 x (a,a,1-2a) */
static const double qp2[] = {
    1.6666666666666666667e-1, 1.6666666666666666667e-1, 6.6666666666666666667e-1,
    1.6666666666666666667e-1, 6.6666666666666666667e-1, 1.6666666666666666667e-1,
    6.6666666666666666667e-1, 1.6666666666666666667e-1, 1.6666666666666666667e-1,
};
static const double qw2[] = {
    3.3333333333333333333e-1, 3.3333333333333333333e-1, 3.3333333333333333333e-1,
};
/* degree 4, 6 points: 2 x (a,a,1-2a) */
static const double qp4[] = {
    9.1576213509770743460e-2, 9.1576213509770743460e-2, 8.1684757298045851308e-1,
    9.1576213509770743460e-2, 8.1684757298045851308e-1, 9.1576213509770743460e-2,
    8.1684757298045851308e-1, 9.1576213509770743460e-2, 9.1576213509770743460e-2,
    4.4594849091596488632e-1, 4.4594849091596488632e-1, 1.0810301816807022736e-1,
    4.4594849091596488632e-1, 1.0810301816807022736e-1, 4.4594849091596488632e-1,
    1.0810301816807022736e-1, 4.4594849091596488632e-1, 4.4594849091596488632e-1,
};
static const double qw4[] = {
    1.0995174365532186764e-1, 1.0995174365532186764e-1, 1.0995174365532186764e-1,
    2.2338158967801146570e-1, 2.2338158967801146570e-1, 2.2338158967801146570e-1,
};
/* degree 5, 7 points: centroid + 2 x (a,a,1-2a) */
static const double qp5[] = {
    3.3333333333333333333e-1, 3.3333333333333333333e-1, 3.3333333333333333333e-1,
    4.7014206410511508977e-1, 4.7014206410511508977e-1, 5.9715871789769820459e-2,
    4.7014206410511508977e-1, 5.9715871789769820459e-2, 4.7014206410511508977e-1,
    5.9715871789769820459e-2, 4.7014206410511508977e-1, 4.7014206410511508977e-1,
    1.0128650732345633880e-1, 1.0128650732345633880e-1, 7.9742698535308732240e-1,
    1.0128650732345633880e-1, 7.9742698535308732240e-1, 1.0128650732345633880e-1,
    7.9742698535308732240e-1, 1.0128650732345633880e-1, 1.0128650732345633880e-1,
};
static const double qw5[] = {
    2.2500000000000000000e-1, 1.3239415278850618074e-1, 1.3239415278850618074e-1,
    1.3239415278850618074e-1, 1.2593918054482715260e-1, 1.2593918054482715260e-1,
    1.2593918054482715260e-1,
};
/* degree 6, 12 points: 2 x (a,a,1-2a) + 1 x (a,b,1-a-b) */
static const double qp6[] = {
    2.4928674517091042129e-1, 2.4928674517091042129e-1, 5.0142650965817915742e-1,
    2.4928674517091042129e-1, 5.0142650965817915742e-1, 2.4928674517091042129e-1,
    5.0142650965817915742e-1, 2.4928674517091042129e-1, 2.4928674517091042129e-1,
    6.3089014491502228340e-2, 6.3089014491502228340e-2, 8.7382197101699554332e-1,
    6.3089014491502228340e-2, 8.7382197101699554332e-1, 6.3089014491502228340e-2,
    8.7382197101699554332e-1, 6.3089014491502228340e-2, 6.3089014491502228340e-2,
    5.3145049844816947353e-2, 3.1035245103378440542e-1, 6.3650249912139864723e-1,
    5.3145049844816947353e-2, 6.3650249912139864723e-1, 3.1035245103378440542e-1,
    3.1035245103378440542e-1, 5.3145049844816947353e-2, 6.3650249912139864723e-1,
    3.1035245103378440542e-1, 6.3650249912139864723e-1, 5.3145049844816947353e-2,
    6.3650249912139864723e-1, 5.3145049844816947353e-2, 3.1035245103378440542e-1,
    6.3650249912139864723e-1, 3.1035245103378440542e-1, 5.3145049844816947353e-2,
};
static const double qw6[] = {
    1.1678627572637936603e-1, 1.1678627572637936603e-1, 1.1678627572637936603e-1,
    5.0844906370206816921e-2, 5.0844906370206816921e-2, 5.0844906370206816921e-2,
    8.2851075618373575194e-2, 8.2851075618373575194e-2, 8.2851075618373575194e-2,
    8.2851075618373575194e-2, 8.2851075618373575194e-2, 8.2851075618373575194e-2,
};
/* degree 7, 15 points: 3 x (a,a,1-2a) + 1 x (a,b,1-a-b) */
static const double qp7[] = {
    5.9000000000000000000e-2, 5.9000000000000000000e-2, 8.8200000000000000000e-1,
    5.9000000000000000000e-2, 8.8200000000000000000e-1, 5.9000000000000000000e-2,
    8.8200000000000000000e-1, 5.9000000000000000000e-2, 5.9000000000000000000e-2,
    2.4148130425621528219e-1, 2.4148130425621528219e-1, 5.1703739148756943562e-1,
    2.4148130425621528219e-1, 5.1703739148756943562e-1, 2.4148130425621528219e-1,
    5.1703739148756943562e-1, 2.4148130425621528219e-1, 2.4148130425621528219e-1,
    4.7271823102155969645e-1, 4.7271823102155969645e-1, 5.4563537956880607108e-2,
    4.7271823102155969645e-1, 5.4563537956880607108e-2, 4.7271823102155969645e-1,
    5.4563537956880607108e-2, 4.7271823102155969645e-1, 4.7271823102155969645e-1,
    6.8766342738792786201e-1, 2.6581147001159385115e-1, 4.6525102600478286841e-2,
    6.8766342738792786201e-1, 4.6525102600478286841e-2, 2.6581147001159385115e-1,
    2.6581147001159385115e-1, 6.8766342738792786201e-1, 4.6525102600478286841e-2,
    2.6581147001159385115e-1, 4.6525102600478286841e-2, 6.8766342738792786201e-1,
    4.6525102600478286841e-2, 6.8766342738792786201e-1, 2.6581147001159385115e-1,
    4.6525102600478286841e-2, 2.6581147001159385115e-1, 6.8766342738792786201e-1,
};
static const double qw7[] = {
    4.2778521676303237595e-2, 4.2778521676303237595e-2, 4.2778521676303237595e-2,
    1.2795014615079552179e-1, 1.2795014615079552179e-1, 1.2795014615079552179e-1,
    4.9793371913404150914e-2, 4.9793371913404150914e-2, 4.9793371913404150914e-2,
    5.6405646796415211518e-2, 5.6405646796415211518e-2, 5.6405646796415211518e-2,
    5.6405646796415211518e-2, 5.6405646796415211518e-2, 5.6405646796415211518e-2,
};
/* degree 8, 16 points: centroid + 3 x (a,a,1-2a) + 1 x (a,b,1-a-b) */
static const double qp8[] = {
    3.3333333333333333333e-1, 3.3333333333333333333e-1, 3.3333333333333333333e-1,
    4.5929258829272315603e-1, 4.5929258829272315603e-1, 8.1414823414553687942e-2,
    4.5929258829272315603e-1, 8.1414823414553687942e-2, 4.5929258829272315603e-1,
    8.1414823414553687942e-2, 4.5929258829272315603e-1, 4.5929258829272315603e-1,
    1.7056930775176020662e-1, 1.7056930775176020662e-1, 6.5886138449647958676e-1,
    1.7056930775176020662e-1, 6.5886138449647958676e-1, 1.7056930775176020662e-1,
    6.5886138449647958676e-1, 1.7056930775176020662e-1, 1.7056930775176020662e-1,
    5.0547228317030975458e-2, 5.0547228317030975458e-2, 8.9890554336593804908e-1,
    5.0547228317030975458e-2, 8.9890554336593804908e-1, 5.0547228317030975458e-2,
    8.9890554336593804908e-1, 5.0547228317030975458e-2, 5.0547228317030975458e-2,
    7.2849239295540428124e-1, 8.3947774099576053372e-3, 2.6311282963463811342e-1,
    7.2849239295540428124e-1, 2.6311282963463811342e-1, 8.3947774099576053372e-3,
    8.3947774099576053372e-3, 7.2849239295540428124e-1, 2.6311282963463811342e-1,
    8.3947774099576053372e-3, 2.6311282963463811342e-1, 7.2849239295540428124e-1,
    2.6311282963463811342e-1, 7.2849239295540428124e-1, 8.3947774099576053372e-3,
    2.6311282963463811342e-1, 8.3947774099576053372e-3, 7.2849239295540428124e-1,
};
static const double qw8[] = {
    1.4431560767778716825e-1, 9.5091634267284624794e-2, 9.5091634267284624794e-2,
    9.5091634267284624794e-2, 1.0321737053471825028e-1, 1.0321737053471825028e-1,
    1.0321737053471825028e-1, 3.2458497623198080311e-2, 3.2458497623198080311e-2,
    3.2458497623198080311e-2, 2.7230314174434994265e-2, 2.7230314174434994265e-2,
    2.7230314174434994265e-2, 2.7230314174434994265e-2, 2.7230314174434994265e-2,
    2.7230314174434994265e-2,
};
/* degree 9, 19 points: centroid + 4 x (a,a,1-2a) + 1 x (a,b,1-a-b) */
static const double qp9[] = {
    3.3333333333333333333e-1, 3.3333333333333333333e-1, 3.3333333333333333333e-1,
    4.8968251919873762778e-1, 4.8968251919873762778e-1, 2.0634961602524744433e-2,
    4.8968251919873762778e-1, 2.0634961602524744433e-2, 4.8968251919873762778e-1,
    2.0634961602524744433e-2, 4.8968251919873762778e-1, 4.8968251919873762778e-1,
    1.8820353561903273024e-1, 1.8820353561903273024e-1, 6.2359292876193453952e-1,
    1.8820353561903273024e-1, 6.2359292876193453952e-1, 1.8820353561903273024e-1,
    6.2359292876193453952e-1, 1.8820353561903273024e-1, 1.8820353561903273024e-1,
    4.3708959149293663727e-1, 4.3708959149293663727e-1, 1.2582081701412672546e-1,
    4.3708959149293663727e-1, 1.2582081701412672546e-1, 4.3708959149293663727e-1,
    1.2582081701412672546e-1, 4.3708959149293663727e-1, 4.3708959149293663727e-1,
    4.4729513394452709865e-2, 4.4729513394452709865e-2, 9.1054097321109458027e-1,
    4.4729513394452709865e-2, 9.1054097321109458027e-1, 4.4729513394452709865e-2,
    9.1054097321109458027e-1, 4.4729513394452709865e-2, 4.4729513394452709865e-2,
    2.2196298916076569568e-1, 7.4119859878449802069e-1, 3.6838412054736283635e-2,
    2.2196298916076569568e-1, 3.6838412054736283635e-2, 7.4119859878449802069e-1,
    7.4119859878449802069e-1, 2.2196298916076569568e-1, 3.6838412054736283635e-2,
    7.4119859878449802069e-1, 3.6838412054736283635e-2, 2.2196298916076569568e-1,
    3.6838412054736283635e-2, 2.2196298916076569568e-1, 7.4119859878449802069e-1,
    3.6838412054736283635e-2, 7.4119859878449802069e-1, 2.2196298916076569568e-1,
};
static const double qw9[] = {
    9.7135796282798833819e-2, 3.1334700227139070537e-2, 3.1334700227139070537e-2,
    3.1334700227139070537e-2, 7.9647738927210253033e-2, 7.9647738927210253033e-2,
    7.9647738927210253033e-2, 7.7827541004774279317e-2, 7.7827541004774279317e-2,
    7.7827541004774279317e-2, 2.5577675658698031262e-2, 2.5577675658698031262e-2,
    2.5577675658698031262e-2, 4.3283539377289377289e-2, 4.3283539377289377289e-2,
    4.3283539377289377289e-2, 4.3283539377289377289e-2, 4.3283539377289377289e-2,
    4.3283539377289377289e-2,
};
/* degree 10, 25 points: centroid + 2 x (a,a,1-2a) + 3 x (a,b,1-a-b) */
static const double qp10[] = {
    3.3333333333333333333e-1, 3.3333333333333333333e-1, 3.3333333333333333333e-1,
    1.6291311787409475624e-1, 1.6291311787409475624e-1, 6.7417376425181048753e-1,
    1.6291311787409475624e-1, 6.7417376425181048753e-1, 1.6291311787409475624e-1,
    6.7417376425181048753e-1, 1.6291311787409475624e-1, 1.6291311787409475624e-1,
    2.8503500288387835618e-2, 2.8503500288387835618e-2, 9.4299299942322432876e-1,
    2.8503500288387835618e-2, 9.4299299942322432876e-1, 2.8503500288387835618e-2,
    9.4299299942322432876e-1, 2.8503500288387835618e-2, 2.8503500288387835618e-2,
    3.3669587527823164756e-1, 5.1649261932783793852e-1, 1.4681150539393041392e-1,
    3.3669587527823164756e-1, 1.4681150539393041392e-1, 5.1649261932783793852e-1,
    5.1649261932783793852e-1, 3.3669587527823164756e-1, 1.4681150539393041392e-1,
    5.1649261932783793852e-1, 1.4681150539393041392e-1, 3.3669587527823164756e-1,
    1.4681150539393041392e-1, 3.3669587527823164756e-1, 5.1649261932783793852e-1,
    1.4681150539393041392e-1, 5.1649261932783793852e-1, 3.3669587527823164756e-1,
    6.0732977850084999872e-1, 3.6336261699457052924e-1, 2.9307604504579472045e-2,
    6.0732977850084999872e-1, 2.9307604504579472045e-2, 3.6336261699457052924e-1,
    3.6336261699457052924e-1, 6.0732977850084999872e-1, 2.9307604504579472045e-2,
    3.6336261699457052924e-1, 2.9307604504579472045e-2, 6.0732977850084999872e-1,
    2.9307604504579472045e-2, 6.0732977850084999872e-1, 3.6336261699457052924e-1,
    2.9307604504579472045e-2, 3.6336261699457052924e-1, 6.0732977850084999872e-1,
    8.1301124614982834470e-1, 3.3685698680610287095e-2, 1.5330305516956136820e-1,
    8.1301124614982834470e-1, 1.5330305516956136820e-1, 3.3685698680610287095e-2,
    3.3685698680610287095e-2, 8.1301124614982834470e-1, 1.5330305516956136820e-1,
    3.3685698680610287095e-2, 1.5330305516956136820e-1, 8.1301124614982834470e-1,
    1.5330305516956136820e-1, 8.1301124614982834470e-1, 3.3685698680610287095e-2,
    1.5330305516956136820e-1, 3.3685698680610287095e-2, 8.1301124614982834470e-1,
};
static const double qw10[] = {
    8.3219736986450141525e-2, 5.2651949468244593823e-2, 5.2651949468244593823e-2,
    5.2651949468244593823e-2, 1.0951288340268411120e-2, 1.0951288340268411120e-2,
    1.0951288340268411120e-2, 5.6277279710811180138e-2, 5.6277279710811180138e-2,
    5.6277279710811180138e-2, 5.6277279710811180138e-2, 5.6277279710811180138e-2,
    5.6277279710811180138e-2, 3.5394947791538390997e-2, 3.5394947791538390997e-2,
    3.5394947791538390997e-2, 3.5394947791538390997e-2, 3.5394947791538390997e-2,
    3.5394947791538390997e-2, 2.9322864095652236139e-2, 2.9322864095652236139e-2,
    2.9322864095652236139e-2, 2.9322864095652236139e-2, 2.9322864095652236139e-2,
    2.9322864095652236139e-2,
};
/* degree 12, 33 points: 5 x (a,a,1-2a) + 3 x (a,b,1-a-b) */
static const double qp12[] = {
    4.8821738977380488256e-1, 4.8821738977380488256e-1, 2.3565220452390234871e-2,
    4.8821738977380488256e-1, 2.3565220452390234871e-2, 4.8821738977380488256e-1,
    2.3565220452390234871e-2, 4.8821738977380488256e-1, 4.8821738977380488256e-1,
    1.2757614554158592467e-1, 1.2757614554158592467e-1, 7.4484770891682815065e-1,
    1.2757614554158592467e-1, 7.4484770891682815065e-1, 1.2757614554158592467e-1,
    7.4484770891682815065e-1, 1.2757614554158592467e-1, 1.2757614554158592467e-1,
    4.3972439229446027298e-1, 4.3972439229446027298e-1, 1.2055121541107945404e-1,
    4.3972439229446027298e-1, 1.2055121541107945404e-1, 4.3972439229446027298e-1,
    1.2055121541107945404e-1, 4.3972439229446027298e-1, 4.3972439229446027298e-1,
    2.1317350453210370247e-2, 2.1317350453210370247e-2, 9.5736529909357925951e-1,
    2.1317350453210370247e-2, 9.5736529909357925951e-1, 2.1317350453210370247e-2,
    9.5736529909357925951e-1, 2.1317350453210370247e-2, 2.1317350453210370247e-2,
    2.7121038501211592235e-1, 2.7121038501211592235e-1, 4.5757922997576815531e-1,
    2.7121038501211592235e-1, 4.5757922997576815531e-1, 2.7121038501211592235e-1,
    4.5757922997576815531e-1, 2.7121038501211592235e-1, 2.7121038501211592235e-1,
    6.9583608678780342214e-1, 2.8132558098993954825e-1, 2.2838332222257029610e-2,
    6.9583608678780342214e-1, 2.2838332222257029610e-2, 2.8132558098993954825e-1,
    2.8132558098993954825e-1, 6.9583608678780342214e-1, 2.2838332222257029610e-2,
    2.8132558098993954825e-1, 2.2838332222257029610e-2, 6.9583608678780342214e-1,
    2.2838332222257029610e-2, 6.9583608678780342214e-1, 2.8132558098993954825e-1,
    2.2838332222257029610e-2, 2.8132558098993954825e-1, 6.9583608678780342214e-1,
    6.0894323577978780686e-1, 2.7571326968551419397e-1, 1.1534349453469799917e-1,
    6.0894323577978780686e-1, 1.1534349453469799917e-1, 2.7571326968551419397e-1,
    2.7571326968551419397e-1, 6.0894323577978780686e-1, 1.1534349453469799917e-1,
    2.7571326968551419397e-1, 1.1534349453469799917e-1, 6.0894323577978780686e-1,
    1.1534349453469799917e-1, 6.0894323577978780686e-1, 2.7571326968551419397e-1,
    1.1534349453469799917e-1, 2.7571326968551419397e-1, 6.0894323577978780686e-1,
    8.5801403354407263059e-1, 1.1625191590759714124e-1, 2.5734050548330228168e-2,
    8.5801403354407263059e-1, 2.5734050548330228168e-2, 1.1625191590759714124e-1,
    1.1625191590759714124e-1, 8.5801403354407263059e-1, 2.5734050548330228168e-2,
    1.1625191590759714124e-1, 2.5734050548330228168e-2, 8.5801403354407263059e-1,
    2.5734050548330228168e-2, 8.5801403354407263059e-1, 1.1625191590759714124e-1,
    2.5734050548330228168e-2, 1.1625191590759714124e-1, 8.5801403354407263059e-1,
};
static const double qw12[] = {
    2.5731066440455335418e-2, 2.5731066440455335418e-2, 2.5731066440455335418e-2,
    3.4796112930708942989e-2, 3.4796112930708942989e-2, 3.4796112930708942989e-2,
    4.3692544538038402135e-2, 4.3692544538038402135e-2, 4.3692544538038402135e-2,
    6.1662610515590172339e-3, 6.1662610515590172339e-3, 6.1662610515590172339e-3,
    6.2858224217885100354e-2, 6.2858224217885100354e-2, 6.2858224217885100354e-2,
    2.2356773202303445712e-2, 2.2356773202303445712e-2, 2.2356773202303445712e-2,
    2.2356773202303445712e-2, 2.2356773202303445712e-2, 2.2356773202303445712e-2,
    4.0371557766380929518e-2, 4.0371557766380929518e-2, 4.0371557766380929518e-2,
    4.0371557766380929518e-2, 4.0371557766380929518e-2, 4.0371557766380929518e-2,
    1.7316231108658892372e-2, 1.7316231108658892372e-2, 1.7316231108658892372e-2,
    1.7316231108658892372e-2, 1.7316231108658892372e-2, 1.7316231108658892372e-2,
};

typedef struct rule {
    int degree;
    int n;
    const double *bary, *w;
} rule;

#define RULE(d) {d, (int)(sizeof qw##d / sizeof qw##d[0]), qp##d, qw##d}
static const rule rules[] = {RULE(1), RULE(2), RULE(4), RULE(5), RULE(6),
                             RULE(7), RULE(8), RULE(9), RULE(10), RULE(12)};
#define N_RULES (sizeof rules / sizeof rules[0])
#define MAX_RULE_POINTS 33
_Static_assert(sizeof qw12 / sizeof qw12[0] <= MAX_RULE_POINTS,
               "MAX_RULE_POINTS is the largest rule");

static const int rule_degrees[N_RULES] = {1, 2, 4, 5, 6, 7, 8, 9, 10, 12};

/* The cheapest rule exact to at least the given degree. */
static const rule *find_rule(int degree)
{
    if (degree < 1) return NULL;
    for (size_t r = 0; r < N_RULES; r++)
        if (rules[r].degree >= degree) return &rules[r];
    return NULL;
}

const int *cvt_quadrature_degrees(size_t *count)
{
    *count = N_RULES;
    return rule_degrees;
}

cvt_status cvt_quadrature_rule(int degree, size_t *n_points,
                               const double **bary, const double **weights)
{
    const rule *r = find_rule(degree);
    if (!r) return CVT_ERR_INPUT;
    *n_points = (size_t)r->n;
    *bary = r->bary;
    *weights = r->w;
    return CVT_OK;
}

/* ---- moments storage ---- */

void cvt_moments_init(cvt_moments *m, const cvt_allocator *a)
{
    memset(m, 0, sizeof *m);
    m->alloc = a;
}

void cvt_moments_free(cvt_moments *m)
{
    cvt_free(m->alloc, m->mass);
    cvt_free(m->alloc, m->mx);
    cvt_free(m->alloc, m->my);
    cvt_free(m->alloc, m->e2);
    cvt_free(m->alloc, m->einf);
    const cvt_allocator *a = m->alloc;
    cvt_moments_init(m, a);
}

cvt_status cvt_moments_reserve(cvt_moments *m, size_t n)
{
    if (n <= m->cap && m->mass) return CVT_OK;
    double **arr[5] = {&m->mass, &m->mx, &m->my, &m->e2, &m->einf};
    size_t cap = m->cap;
    for (int j = 0; j < 5; j++) {
        /* Every array starts from the same capacity and grows by the same
         * rule, so they end with one common capacity.  After a failure the
         * arrays grown so far are merely larger than m->cap says. */
        size_t c = m->cap;
        CVT_TRY(cvt_grow(m->alloc, (void **)arr[j], &c, n, sizeof(double)));
        cap = c;
    }
    m->cap = cap;
    return CVT_OK;
}

/* ---- L-inf split of a fan triangle ---- */

static inline double cross2(double ax, double ay, double bx, double by)
{
    return ax * by - ay * bx;
}

/* Where the edge a -> b crosses the line u = 0 (u = x - y or x + y, with
 * values ua, ub at the ends), as a parameter in (0, 1); 0 when it does not
 * cross.  The segment a-b of a fan triangle meets each diagonal line at
 * most once, and only on the ray inside the triangle's angle at g. */
static inline double crossing(double ua, double ub)
{
    return ua * ub < 0 ? ua / (ua - ub) : 0.0;
}

/* Cuts the edge a -> b of T = (0, a, b) at its crossings with the diagonals
 * x = y and x = -y: T is the sum of the pieces (0, p_j, p_j+1), j = 0..2,
 * p_0 = a, p_3 = b (unused pieces have p_j = p_j+1), each within one
 * sector.  Returns 0 when the edge crosses neither diagonal. */
static inline int split_diagonals(double ax, double ay, double bx, double by,
                                  double *px, double *py)
{
    const double t1 = crossing(ax - ay, bx - by);
    const double t2 = crossing(ax + ay, bx + by);
    const double lo = t1 < t2 ? t1 : t2, hi = t1 < t2 ? t2 : t1;
    const double dx = bx - ax, dy = by - ay;
    px[0] = ax;
    py[0] = ay;
    px[1] = ax + lo * dx;
    py[1] = ay + lo * dy;
    px[2] = ax + hi * dx;
    py[2] = ay + hi * dy;
    px[3] = bx;
    py[3] = by;
    return hi > 0;
}

/* 1 when max(|x|,|y|)^2 = x^2 on the piece (0, p, q) of one sector: the
 * direction p + q lies inside the sector. */
static inline int branch_is_x(double px, double py, double qx, double qy)
{
    return fabs(px + qx) >= fabs(py + qy);
}

/* ---- uniform density: closed forms ---- */

static cvt_status integrate_uniform(const cvt_cells *cells,
                                    const double *gen_xy, double rho0,
                                    int want_linf, cvt_moments *out)
{
    const cvt_idx *start = cells->start;
    const double *vx = cells->vx, *vy = cells->vy;
    int ok = 1;
    for (size_t i = 0; i < cells->n; i++) {
        const double gx = gen_xy[2 * i], gy = gen_xy[2 * i + 1];
        const cvt_idx s = start[i], e = start[i + 1];
        double j0 = 0, jx = 0, jy = 0, j2 = 0, jinf = 0;
        for (cvt_idx k = s; k < e; k++) {
            const cvt_idx k1 = k + 1 < e ? k + 1 : s;
            const double ax = vx[k] - gx, ay = vy[k] - gy;
            const double bx = vx[k1] - gx, by = vy[k1] - gy;
            const double J = cross2(ax, ay, bx, by);
            j0 += J;
            jx += J * (ax + bx);
            jy += J * (ay + by);
            j2 += J * ((ax * ax + ax * bx + bx * bx) +
                       (ay * ay + ay * by + by * by));
            if (want_linf) {
                double px[4], py[4];
                /* uncut: the one piece is the triangle itself */
                const int p0 = split_diagonals(ax, ay, bx, by, px, py) ? 0 : 2;
                for (int p = p0; p < 3; p++) {
                    const double x0 = px[p], y0 = py[p];
                    const double x1 = px[p + 1], y1 = py[p + 1];
                    const double qx = x0 * x0 + x0 * x1 + x1 * x1;
                    const double qy = y0 * y0 + y0 * y1 + y1 * y1;
                    jinf += cross2(x0, y0, x1, y1) *
                            (branch_is_x(x0, y0, x1, y1) ? qx : qy);
                }
            }
        }
        const double mass = rho0 * (0.5 * j0);
        out->mass[i] = mass;
        out->mx[i] = rho0 * (jx / 6.0) + gx * mass;
        out->my[i] = rho0 * (jy / 6.0) + gy * mass;
        out->e2[i] = rho0 * (j2 / 12.0);
        if (want_linf) out->einf[i] = rho0 * (jinf / 12.0);
        ok &= (fabs(out->mx[i]) <= DBL_MAX) & (fabs(out->my[i]) <= DBL_MAX) &
              (fabs(out->e2[i]) <= DBL_MAX) & (fabs(jinf) <= DBL_MAX);
    }
    return ok ? CVT_OK : CVT_ERR_INPUT;
}

/* ---- general density: blocked quadrature ----
 *
 * Fan triangles (and, for the L-inf energy, the pieces of cut ones) are
 * gathered as "tasks" into a block of up to cap tasks (a multiple of 8), in
 * cell order.  A full block of nt tasks is processed in four passes, each a
 * loop over the tasks with unit stride; T is nt rounded up to 8:
 * 1. the quadrature points, point-major (point k of task t at k * T + t):
 *    p = g + (l1 a + l2 b);
 * 2. rho at all np * T points, in slices of CVT_DENSITY_BLOCK (each a
 *    multiple of 8 points, so the density works in place);
 * 3. per task, the rule's sums, kept in registers over the points
 *      m = sum w r, s1 = sum w l1 r, s2 = sum w l2 r,
 *      t11 = sum w l1^2 r, t12 = sum w l1 l2 r, t22 = sum w l2^2 r,
 *    and from them, with p = l1 a + l2 b and A the signed area,
 *      A sum w r = A m,  A sum w r p_x = A (s1 ax + s2 bx),
 *      A sum w r p_x^2 = A qx,  qx = t11 ax^2 + 2 t12 ax bx + t22 bx^2
 *    (and y alike), written per task;
 * 4. a scalar pass adding the tasks into their cells, in task order.
 * Passes 1 and 3 run on groups of 4 tasks (GNU vector extensions); the
 * slots past nt in a group or a row hold valid points from earlier blocks
 * (or from the set-up), are computed along and never read.  A cell is
 * written once, when its last task is in: its sums carry over from one
 * block to the next, so they do not depend on where blocks end (and are the
 * same with and without want_linf, see test_linf_flag). */

enum { TASK_MOMENTS = 1, TASK_EINF_X = 2, TASK_EINF_Y = 4 };
/* points a block holds (a multiple of CVT_DENSITY_BLOCK is not needed:
 * every slice is a multiple of 8), and the most tasks.  A block is flushed
 * when the next whole cell does not fit, and its rows are padded to a
 * multiple of 8 tasks, whose points are evaluated too: with 512 points a
 * degree-10 rule (25 points) held 16 tasks, two 6-triangle cells filled 12
 * of them, and a costly density took 18% longer than before blocks; 2048
 * leaves a few per cent (the same results: a task's sums do not depend on
 * its block). */
#define QB_POINTS 2048
#define QB_TASKS 128

typedef double v4d __attribute__((vector_size(4 * sizeof(double))));
typedef long long v4l __attribute__((vector_size(4 * sizeof(long long))));

/* Loads and stores of 4 doubles at a 32-byte aligned address (every array
 * of the block is aligned, and every index is a multiple of 4). */
static inline v4d ld4(const double *p)
{
    v4d v;
    memcpy(&v, __builtin_assume_aligned(p, 32), sizeof v);
    return v;
}

static inline void st4(double *p, v4d v)
{
    memcpy(__builtin_assume_aligned(p, 32), &v, sizeof v);
}

/* The same at any address. */
static inline v4d ldu4(const double *p)
{
    v4d v;
    memcpy(&v, p, sizeof v);
    return v;
}

static inline void stu4(double *p, v4d v) { memcpy(p, &v, sizeof v); }

typedef struct block {
    const cvt_density *rho;
    int np, cap;                        /* points per task, tasks per block */
    int nt;                             /* tasks in use */
    int want_linf;
    double l1[MAX_RULE_POINTS], l2[MAX_RULE_POINTS];
    /* w, w l1, w l2, w l1^2, w l1 l2, w l2^2 of each point, in 4 lanes */
    v4d wk[MAX_RULE_POINTS][6];
    _Alignas(32) double px[QB_POINTS];  /* absolute */
    _Alignas(32) double py[QB_POINTS];
    _Alignas(32) double val[QB_POINTS];
    /* per task: apex, edge ends relative to it, signed area */
    _Alignas(32) double gx[QB_TASKS];
    _Alignas(32) double gy[QB_TASKS];
    _Alignas(32) double ax[QB_TASKS];
    _Alignas(32) double ay[QB_TASKS];
    _Alignas(32) double bx[QB_TASKS];
    _Alignas(32) double by[QB_TASKS];
    _Alignas(32) double area[QB_TASKS];
    /* per task, from pass 3: A m, A sum w r p_x, ..., A qx, A qy */
    _Alignas(32) double cm[QB_TASKS];
    _Alignas(32) double cx[QB_TASKS];
    _Alignas(32) double cy[QB_TASKS];
    _Alignas(32) double c2[QB_TASKS];
    _Alignas(32) double cqx[QB_TASKS];
    _Alignas(32) double cqy[QB_TASKS];
    cvt_idx cell[QB_TASKS];
    int kind[QB_TASKS];
    cvt_moments *out;
    const double *gen_xy;
    cvt_idx cur;                        /* the cell being summed, or CVT_NONE */
    double sm, sx, sy, s2, sinf;        /* its sums so far (relative to g) */
    int finite;                         /* every finished cell is finite */
} block;

/* Writes the finished cell b->cur (if any) from its running sums, with the
 * first moments shifted back to absolute coordinates, and clears the sums.
 * Cells without tasks get zeros from the gathering loop instead. */
static inline void finish_cell(block *b)
{
    const cvt_idx c = b->cur;
    if (c != CVT_NONE) {
        cvt_moments *o = b->out;
        const double gx = b->gen_xy[2 * (size_t)c], gy = b->gen_xy[2 * (size_t)c + 1];
        o->mass[c] = b->sm;
        o->mx[c] = b->sx + gx * b->sm;
        o->my[c] = b->sy + gy * b->sm;
        o->e2[c] = b->s2;
        if (b->want_linf) o->einf[c] = b->sinf;
        b->finite &= (fabs(o->mx[c]) <= DBL_MAX) & (fabs(o->my[c]) <= DBL_MAX) &
                     (fabs(b->s2) <= DBL_MAX) & (fabs(b->sinf) <= DBL_MAX);
    }
    b->sm = b->sx = b->sy = b->s2 = b->sinf = 0;
}

/* Passes 1 and 2: the quadrature points of tasks [0, ng), point k of task t
 * at k * T + t, and rho at them. */
static void eval_points(block *b, int ng, int T)
{
    const int np = b->np;
    for (int t = 0; t < ng; t += 4) {
        const v4d gx = ld4(b->gx + t), ax = ld4(b->ax + t), bx = ld4(b->bx + t);
        const v4d gy = ld4(b->gy + t), ay = ld4(b->ay + t), by = ld4(b->by + t);
        double *px = b->px + t, *py = b->py + t;
        for (int k = 0; k < np; k++) {
            const double l1 = b->l1[k], l2 = b->l2[k];
            st4(px + k * T, gx + (l1 * ax + l2 * bx));
            st4(py + k * T, gy + (l1 * ay + l2 * by));
        }
    }
    const int n = np * T;
    for (int o = 0; o < n; o += CVT_DENSITY_BLOCK) {
        const int m = n - o < CVT_DENSITY_BLOCK ? n - o : CVT_DENSITY_BLOCK;
        cvt_density_eval(b->rho, (size_t)m, b->px + o, b->py + o, b->val + o);
    }
}

/* Pass 3 on tasks [0, ng).  Returns 0 when a value of a task in use was
 * negative or not finite.  A NaN or infinity makes m NaN or infinite (the
 * weights are positive); a negative value has its sign bit set, which the
 * loop collects with one OR, and only when some sign bit is set (a negative
 * value, or -0, which is allowed) are the values compared with 0. */
static int reduce_tasks(block *b, int ng, int T)
{
    const int np = b->np, nt = b->nt;
    v4l bad = {0, 0, 0, 0}, sign = bad;
    for (int t = 0; t < ng; t += 4) {
        v4d m = {0, 0, 0, 0}, s1 = m, s2 = m, t11 = m, t12 = m, t22 = m;
        v4l bits = {0, 0, 0, 0};
        const double *v = b->val + t;
        for (int k = 0; k < np; k++) {
            const v4d r = ld4(v + k * T);
            const v4d *w = b->wk[k];
            m += w[0] * r;
            s1 += w[1] * r;
            s2 += w[2] * r;
            t11 += w[3] * r;
            t12 += w[4] * r;
            t22 += w[5] * r;
            bits |= (v4l)r;
        }
        const v4l lane = {t, t + 1, t + 2, t + 3};
        const v4l used = lane < nt;
        bad |= ~(m <= DBL_MAX) & used;
        sign |= (bits < 0) & used;
        const v4d ax = ld4(b->ax + t), ay = ld4(b->ay + t);
        const v4d bx = ld4(b->bx + t), by = ld4(b->by + t);
        const v4d A = ld4(b->area + t);
        const v4d qx = t11 * (ax * ax) + 2.0 * t12 * (ax * bx) + t22 * (bx * bx);
        const v4d qy = t11 * (ay * ay) + 2.0 * t12 * (ay * by) + t22 * (by * by);
        st4(b->cm + t, A * m);
        st4(b->cx + t, A * (s1 * ax + s2 * bx));
        st4(b->cy + t, A * (s1 * ay + s2 * by));
        st4(b->c2 + t, A * (qx + qy));
        st4(b->cqx + t, A * qx);
        st4(b->cqy + t, A * qy);
    }
    if (bad[0] | bad[1] | bad[2] | bad[3]) return 0;
    if (sign[0] | sign[1] | sign[2] | sign[3])
        for (int k = 0; k < np; k++)
            for (int t = 0; t < nt; t++)
                if (b->val[k * T + t] < 0) return 0;
    return 1;
}

/* Evaluates the block and adds every task into its cell.  Returns 0 on a
 * negative or non-finite density value. */
static int flush(block *b)
{
    const int nt = b->nt;
    if (nt == 0) return 1;
    /* tasks in groups of 4; the points' stride, a multiple of 8 */
    const int ng = (nt + 3) & ~3, T = (nt + 7) & ~7;
    eval_points(b, ng, T);
    if (!reduce_tasks(b, ng, T)) return 0;
    /* pass 4: tasks come in cell order */
    double sm = b->sm, sx = b->sx, sy = b->sy, s2 = b->s2, sinf = b->sinf;
    if (!b->want_linf) {
        for (int t = 0; t < nt; t++) {
            if (b->cell[t] != b->cur) {
                b->sm = sm, b->sx = sx, b->sy = sy, b->s2 = s2;
                finish_cell(b);
                sm = sx = sy = s2 = 0;
                b->cur = b->cell[t];
            }
            sm += b->cm[t];
            sx += b->cx[t];
            sy += b->cy[t];
            s2 += b->c2[t];
        }
    } else {
        for (int t = 0; t < nt; t++) {
            if (b->cell[t] != b->cur) {
                b->sm = sm, b->sx = sx, b->sy = sy, b->s2 = s2, b->sinf = sinf;
                finish_cell(b);
                sm = sx = sy = s2 = sinf = 0;
                b->cur = b->cell[t];
            }
            const int kind = b->kind[t];
            if (kind & TASK_MOMENTS) {
                sm += b->cm[t];
                sx += b->cx[t];
                sy += b->cy[t];
                s2 += b->c2[t];
            }
            if (kind & TASK_EINF_X) sinf += b->cqx[t];
            if (kind & TASK_EINF_Y) sinf += b->cqy[t];
        }
    }
    b->sm = sm, b->sx = sx, b->sy = sy, b->s2 = s2, b->sinf = sinf;
    b->nt = 0;
    return 1;
}

/* Adds T = (0, a, b) of cell i, signed area `area`, as one task, flushing
 * the block first when it is full.  Returns 0 on a bad density value. */
static inline int emit(block *b, size_t i, double gx, double gy, double ax,
                       double ay, double bx, double by, double area, int kind)
{
    if (b->nt == b->cap && !flush(b)) return 0;
    const int t = b->nt++;
    b->gx[t] = gx;
    b->gy[t] = gy;
    b->ax[t] = ax;
    b->ay[t] = ay;
    b->bx[t] = bx;
    b->by[t] = by;
    b->area[t] = area;
    b->cell[t] = (cvt_idx)i;
    b->kind[t] = kind;
    return 1;
}

/* The n fan triangles of cell i (vertices x, y; apex g), as tasks of kind
 * TASK_MOMENTS in slots nt .. nt + n - 1, which the caller has made room
 * for; four triangles at a time, then the rest (with the closing edge).
 * Triangles of zero area are left out, as emit() would. */
static void gather_cell(block *b, size_t i, double gx, double gy,
                        const double *x, const double *y, int n)
{
    const int t0 = b->nt;
    double *tax = b->ax + t0, *tay = b->ay + t0, *tbx = b->bx + t0;
    double *tby = b->by + t0, *tA = b->area + t0;
    double *tgx = b->gx + t0, *tgy = b->gy + t0;
    const v4d g4x = {gx, gx, gx, gx}, g4y = {gy, gy, gy, gy};
    v4l zero = {0, 0, 0, 0};
    int k = 0;
    for (; k + 4 < n; k += 4) {
        const v4d ax = ldu4(x + k) - g4x, ay = ldu4(y + k) - g4y;
        const v4d bx = ldu4(x + k + 1) - g4x, by = ldu4(y + k + 1) - g4y;
        const v4d J = ax * by - ay * bx;
        zero |= J == 0.0;
        stu4(tgx + k, g4x);
        stu4(tgy + k, g4y);
        stu4(tax + k, ax);
        stu4(tay + k, ay);
        stu4(tbx + k, bx);
        stu4(tby + k, by);
        stu4(tA + k, 0.5 * J);
    }
    int nz = (zero[0] | zero[1] | zero[2] | zero[3]) != 0;
    for (; k < n; k++) {
        const int k1 = k + 1 < n ? k + 1 : 0;
        const double ax = x[k] - gx, ay = y[k] - gy;
        const double bx = x[k1] - gx, by = y[k1] - gy;
        const double J = cross2(ax, ay, bx, by);
        nz |= J == 0;
        tgx[k] = gx;
        tgy[k] = gy;
        tax[k] = ax;
        tay[k] = ay;
        tbx[k] = bx;
        tby[k] = by;
        tA[k] = 0.5 * J;
    }
    int t = t0 + n;
    if (nz) {
        /* rare: squeeze out the triangles of zero area */
        t = t0;
        for (int j = t0; j < t0 + n; j++) {
            if (cross2(b->ax[j], b->ay[j], b->bx[j], b->by[j]) == 0) continue;
            b->gx[t] = b->gx[j];
            b->gy[t] = b->gy[j];
            b->ax[t] = b->ax[j];
            b->ay[t] = b->ay[j];
            b->bx[t] = b->bx[j];
            b->by[t] = b->by[j];
            b->area[t] = b->area[j];
            t++;
        }
    }
    for (int j = t0; j < t; j++) {
        b->cell[j] = (cvt_idx)i;
        b->kind[j] = TASK_MOMENTS;
    }
    b->nt = t;
}

static cvt_status integrate_quadrature(const cvt_cells *cells,
                                       const double *gen_xy,
                                       const cvt_density *rho, const rule *r,
                                       int want_linf, cvt_moments *out)
{
    block b;
    b.rho = rho;
    b.np = r->n;
    b.cap = (QB_POINTS / r->n) & ~7;
    if (b.cap > QB_TASKS) b.cap = QB_TASKS;
    b.nt = 0;
    b.want_linf = want_linf;
    b.out = out;
    b.gen_xy = gen_xy;
    b.cur = CVT_NONE;
    b.finite = 1;
    b.sm = b.sx = b.sy = b.s2 = b.sinf = 0;
    for (int k = 0; k < r->n; k++) {
        const double l1 = r->bary[3 * k + 1], l2 = r->bary[3 * k + 2];
        const double w = r->w[k];
        b.l1[k] = l1;
        b.l2[k] = l2;
        const double wk[6] = {w, w * l1, w * l2, w * (l1 * l1),
                              w * (l1 * l2), w * (l2 * l2)};
        for (int j = 0; j < 6; j++)
            b.wk[k][j] = (v4d){wk[j], wk[j], wk[j], wk[j]};
    }
    /* slots a short block leaves unused are computed too: give them a
     * point where rho is defined (a task of zero size at generator 0) */
    for (int t = 0; t < QB_TASKS; t++) {
        b.gx[t] = gen_xy[0];
        b.gy[t] = gen_xy[1];
        b.ax[t] = b.ay[t] = b.bx[t] = b.by[t] = b.area[t] = 0;
    }
    for (int k = 0; k < QB_POINTS; k++) {
        b.px[k] = gen_xy[0];
        b.py[k] = gen_xy[1];
    }
    const cvt_idx *start = cells->start;
    const double *vx = cells->vx, *vy = cells->vy;
    for (size_t i = 0; i < cells->n; i++) {
        const double gx = gen_xy[2 * i], gy = gen_xy[2 * i + 1];
        const cvt_idx s = start[i], e = start[i + 1];
        /* a cell with tasks is written when its last one is in
         * (finish_cell); one without gets zeros here */
        if (!want_linf && e - s <= (cvt_idx)b.cap) {
            /* the whole cell into a block with room for it */
            if (e - s > (cvt_idx)(b.cap - b.nt) && !flush(&b))
                return CVT_ERR_INPUT;
            const int nt0 = b.nt;
            gather_cell(&b, i, gx, gy, vx + s, vy + s, (int)(e - s));
            if (b.nt == nt0)
                out->mass[i] = out->mx[i] = out->my[i] = out->e2[i] = 0;
            continue;
        }
        int any = 0;
        for (cvt_idx k = s; k < e; k++) {
            const cvt_idx k1 = k + 1 < e ? k + 1 : s;
            const double ax = vx[k] - gx, ay = vy[k] - gy;
            const double bx = vx[k1] - gx, by = vy[k1] - gy;
            const double J = cross2(ax, ay, bx, by);
            if (J == 0) continue;
            any = 1;
            int kind = TASK_MOMENTS, cut = 0;
            double px[4], py[4];
            if (want_linf) {
                cut = split_diagonals(ax, ay, bx, by, px, py);
                /* an uncut triangle lies in one sector: its own rho values
                 * give the L-inf energy too */
                if (!cut)
                    kind |= branch_is_x(ax, ay, bx, by) ? TASK_EINF_X
                                                        : TASK_EINF_Y;
            }
            if (!emit(&b, i, gx, gy, ax, ay, bx, by, 0.5 * J, kind))
                return CVT_ERR_INPUT;
            for (int p = 0; cut && p < 3; p++) {
                const double x0 = px[p], y0 = py[p];
                const double x1 = px[p + 1], y1 = py[p + 1];
                const double Jp = cross2(x0, y0, x1, y1);
                if (Jp == 0) continue;
                const int br = branch_is_x(x0, y0, x1, y1) ? TASK_EINF_X
                                                           : TASK_EINF_Y;
                if (!emit(&b, i, gx, gy, x0, y0, x1, y1, 0.5 * Jp, br))
                    return CVT_ERR_INPUT;
            }
        }
        if (!any) {
            out->mass[i] = out->mx[i] = out->my[i] = out->e2[i] = 0;
            if (want_linf) out->einf[i] = 0;
        }
    }
    if (!flush(&b)) return CVT_ERR_INPUT;
    finish_cell(&b);
    return b.finite ? CVT_OK : CVT_ERR_INPUT;
}

cvt_status cvt_integrate_serial(const cvt_cells *cells, const double *gen_xy,
                                const cvt_density *rho, int degree,
                                int want_linf, cvt_moments *out)
{
    const rule *r = find_rule(degree);
    if (!r || !cells || !rho || !out || (cells->n && !gen_xy))
        return CVT_ERR_INPUT;
    CVT_TRY(cvt_moments_reserve(out, cells->n));
    out->n = cells->n;
    if (cells->n == 0) return CVT_OK;
    if (cvt_density_is_uniform(rho)) {
        double x = gen_xy[0], y = gen_xy[1], rho0;
        cvt_density_eval(rho, 1, &x, &y, &rho0);
        if (!(rho0 >= 0.0 && rho0 <= DBL_MAX)) return CVT_ERR_INPUT;
        return integrate_uniform(cells, gen_xy, rho0, want_linf, out);
    }
    return integrate_quadrature(cells, gen_xy, rho, r, want_linf, out);
}
