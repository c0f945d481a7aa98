# dualsteer-generated model=toy source-hash=ba9cc2452c82febf4d35 sympy=1.14.0
# GENERATED FILE - do not edit. Made by derive/ from the model structure in
# derive/models.py (one articulation, one cylinder, one valve (fast tests)).
# Regenerate with `dualsteer derive` (or `make derive`); `dualsteer derive --check`
# fails when this file is stale.
"""CasADi backend of model 'toy' (generated)."""
import casadi as ca

N_STATES = 13
N_PARAMETERS = 59
N_INPUTS = 1
N_OUTPUTS = 33


def _Fade(x, w):
    return ca.if_else(((x) <= (0.0)), 0.0, ca.if_else(((w) > (x)), ((x)**3)*(10.0*((w)*(w)) - 15.0*w*x + 6.0*((x)*(x)))/((w)**5), 1.0))


def _Ramp(x, w):
    return ca.if_else(((x) <= (0.0)), 0.0, ca.if_else(((w) > (x)), ((x)**3)*(6.0*((w)*(w)) - 8.0*w*x + 3.0*((x)*(x)))/((w)**4), x))


def _RampIntegral(x, w):
    return ca.if_else(((x) <= (0.0)), 0.0, ca.if_else(((w) > (x)), ((1.0/10.0))*((x)**4)*(15.0*((w)*(w)) - 16.0*w*x + 5.0*((x)*(x)))/((w)**4), -(1.0/10.0)*((w)*(w)) + ((1.0/2.0))*((x)*(x))))


def _residual(t, y, yp, p, u):
    w0 = -p[3]
    w1 = -p[9] - w0
    w2 = ca.cos(y[0])
    w3 = -p[1]
    w4 = -p[7] - w3
    w5 = ca.sin(y[0])
    w6 = w4*w5
    w7 = -p[4] + p[7]
    w8 = ca.sin(y[1])
    w9 = ((w7)*(w7))
    w10 = -p[5] + p[8]
    w11 = ((w10)*(w10))
    w12 = -p[6] + p[9]
    w13 = ((w12)*(w12))
    w14 = w11 + w13 + w9
    w15 = ca.sqrt(w14)
    w16 = (1.0/(w15))
    w17 = w16*w8
    w18 = ca.cos(y[1])
    w19 = -w12*w16*w18 + w17*w7
    w20 = -w19
    w21 = y[2]*w20 + w15*w20
    w22 = w12*w17 + w16*w18*w7
    w23 = w1*w5 + w2*w4
    w24 = -w23
    w25 = y[5]*w20
    w26 = -w22
    w27 = y[2]*w26 + w15*w26
    w28 = y[4]*w27 + w25
    w29 = -w1*w2 + w6
    w30 = -w29
    w31 = p[14] + w3
    w32 = p[16] + w0
    w33 = ((y[3])*(y[3]))
    w34 = w32*w33
    w35 = -w31
    w36 = -p[6]
    w37 = p[23] + w36
    w38 = -p[4]
    w39 = p[21] + w38
    w40 = -w39
    w41 = (1.0/(w14))
    w42 = w10*w41
    w43 = w42*w7
    w44 = w41*w9
    w45 = w11*w41
    w46 = w44 + w45
    w47 = (1.0/(w46))
    w48 = w13/((w14)*(w14))
    w49 = w47*w48
    w50 = w10*w49*w7 - w43*w47 + w43
    w51 = w44*w47
    w52 = w11*w47
    w53 = w48*w52
    w54 = w45 + w51 + w53
    w55 = w12*w42
    w56 = (1.0/ca.sqrt(w46))
    w57 = w44*w56 + w45*w56
    w58 = w56*w57
    w59 = -w55*w58 + w55
    w60 = p[28] + w38
    w61 = w59*w60
    w62 = p[30] + w36
    w63 = w50*w62
    w64 = w61 - w63
    w65 = w16*w7
    w66 = y[2]*w65
    w67 = w54*w60
    w68 = p[29] - p[5]
    w69 = -w50*w68 + w67
    w70 = -w58*w66 - w69
    w71 = w59*w68
    w72 = y[2]*w12/((w14)**((3.0/2.0)))
    w73 = w52*w72
    w74 = w47*w72*w9 + w54*w62 - w71 + w73
    w75 = ((y[4])*(y[4]))
    w76 = w37*w75
    w77 = -y[4]*w39 - y[4]*w40
    w78 = y[4]*w50
    w79 = y[4]*w54*w62 - y[4]*w71
    w80 = y[4]*w59
    w81 = y[2]*w75
    w82 = -w51*w81 - w53*w81
    w83 = w16*w82
    w84 = 0.0
    w85 = y[4]*w50*w68 - y[4]*w67
    w86 = 2.0*y[5]*y[4]*w56
    w87 = w56*(w43*w56*w81 - w55*w86)
    w88 = -w11*w56*w72*w75 - w65*w86
    w89 = w56*w88
    w90 = w10*w83 - w55*w89 + w65*w87 + w77*w78 - w78*w85 + w79*w80 - w80*w84
    w91 = w12*w41*w7
    w92 = -w58*w91 + w91
    w93 = y[4]*w61 - y[4]*w63
    w94 = w13*w41
    w95 = ((w57)*(w57)) + w94
    w96 = y[4]*w84
    w97 = -y[4]*w54*w79 + y[4]*w77*w92 + w12*w83 + w57*w88 + w78*w93 - w95*w96
    w98 = w44 + w45*w47 + w49*w9
    w99 = w10*w16
    w100 = y[4]*w54*w85 + y[4]*w77*w98 + w16*w7*w82 - w80*w93 - w87*w99 - w89*w91 - w92*w96
    w101 = w50*w75
    w102 = w101*w59
    w103 = y[2] - p[31] + w15
    w104 = -p[32] + w103
    w105 = y[5]*p[40]
    w106 = -w103
    h0 = ((p[33])*(p[33]))
    h1 = ((1.0/4.0))*3.141592653589793
    h2 = h1*(-((p[34])*(p[34])) + h0)
    F_P1 = -y[5]*p[36]/ca.sqrt(((y[5])*(y[5])) + ((p[46])*(p[46]))) - y[5]*p[37] + ((1.0/4.0))*3.141592653589793*h0*y[11] - h2*y[12]
    w107 = (F_P1 - _Ramp(p[39]*_Ramp(w104, p[41]) + w105*_Fade(w104, p[41]), 1.0) + _Ramp(p[39]*_Ramp(w106, p[41]) - w105*_Fade(w106, p[41]), 1.0))/ca.sqrt(((y[2])*(y[2])) + 2.0*y[2]*w15 + w14)
    w108 = y[2]*w107 + w107*w15
    w109 = -w68
    w110 = -w62
    w111 = -w54*w62 + w71
    w112 = -w60
    w113 = w12*w16
    w114 = w113*w70 + w64*w99 + w65*w74
    w115 = y[5]*w26
    h3 = -y[10]
    h4 = (1.0/(p[42]))
    h5 = ((p[45])*(p[45]))
    h6 = -h3 - y[11]
    h7 = _Ramp(u[0], p[55]) - _Ramp(u[0] - 1.0, p[55])
    h8 = (1.0/(p[43]))
    h9 = 2.0*((p[56])*(p[56]))*((p[53])*(p[53]))*((p[54])*(p[54]))*h8
    h10 = ((h7)*(h7))*h9
    h11 = ca.sqrt(2.0)
    h12 = ca.sqrt(h8)
    h13 = p[53]*p[54]*h11*h12
    h14 = p[56]*h13
    h15 = h14*h7
    h16 = 2.0*h13
    h17 = h16*h6*h7/(h15 + ca.sqrt(h10 + 4.0*ca.sqrt(h5 + ((h6)*(h6)))))
    h18 = -h3 - y[12]
    h19 = _Ramp(-u[0], p[55]) - _Ramp(-u[0] - 1.0, p[55])
    h20 = ((h19)*(h19))*h9
    h21 = h14*h19
    h22 = h16*h19
    h23 = h18*h22/(h21 + ca.sqrt(h20 + 4.0*ca.sqrt(((h18)*(h18)) + h5)))
    h24 = -y[12]
    h25 = p[38]*(h24 + y[11])
    h26 = p[57] - p[44]
    h27 = y[2] - p[31] + ca.sqrt(((-p[4] + p[7])*(-p[4] + p[7])) + ((-p[5] + p[8])*(-p[5] + p[8])) + ((-p[6] + p[9])*(-p[6] + p[9])))
    h28 = h0*h1
    h29 = p[48] + p[35]
    h30 = -p[44] + y[11]
    h31 = -p[44] - h24
    return ca.vertcat(-yp[0] + y[3], p[6] + w0 + w1*w2 + w21 - w6, y[2]*w22 + p[4] + w15*w22 + w23 + w3, y[3]*w24 + w28, y[5]*w22 + y[4]*w21 + y[3]*w30, p[10]*p[0]*(-w2*w31 - w32*w5) + p[10]*(-w31*w34 - w34*w35) - y[8]*w24 - y[9]*w30 + yp[3]*(p[12] + p[10]*(((w32)*(w32)) + ((w35)*(w35)))), y[7]*p[24]*w114 + y[6]*(p[19] + p[17]*(((w37)*(w37)) + ((w40)*(w40))) + p[25]*((w50)*(w50)) + p[26]*((w54)*(w54)) + p[27]*((w59)*(w59)) + p[24]*(((w64)*(w64)) + ((w70)*(w70)) + ((w74)*(w74)))) + p[17]*p[0]*(-w18*w39 - w37*w8) + p[17]*(-w39*w76 - w40*w76) + p[24]*p[0]*(-w111*(w18*w92 - w8*w98) - w56*w66*(w18*w57 + w56*w8*w91) + w64*(w18*w59 - w50*w8) - w69*(w18*w95 - w8*w92) - w73*w8) + p[24]*(w100*w74 + w64*w90 + w70*w97) - y[8]*w27 - y[9]*w21 - w108*(w113*(w109*w50 - w112*w54 - w69) + w65*(-w109*w59 + w110*w54 - w111) + w99*(-w110*w50 + w112*w59 + w64)) + w50*(-p[26]*w54*w59*w75 + p[27]*w54*w59*w75) + w54*(p[25]*w102 - p[27]*w102) + w59*(-p[25]*w101*w54 + p[26]*w50*w54*w75), y[7]*p[24]*(w46 + w94) + y[6]*p[24]*w114 + p[24]*p[0]*w20 + p[24]*(w100*w65 + w113*w97 + w90*w99) - y[8]*w20 - y[9]*w22 - w108, y[7]*w20 + y[4]*w115 + y[4]*(y[4]*(y[2]*w19 + w15*w19) + w115) + y[6]*w27 + yp[3]*w24 + w29*w33, y[7]*w22 + y[4]*w25 + y[4]*w28 + y[6]*w21 + yp[3]*w30 + w24*w33, -p[49] + p[47]*h4*yp[10] + p[51]*_Ramp(-p[50] - p[44] - h3, p[52]) + h17 + h23, y[5]*h28 - p[58]*_Ramp(-h26 - y[11], p[52]) - h17 + h22*h30/(h21 + ca.sqrt(h20 + 4.0*ca.sqrt(((h30)*(h30)) + h5))) + h25 + h4*yp[11]*(h27*h28 + h29), -y[5]*h2 - p[58]*_Ramp(-h26 - y[12], p[52]) + 2.0*p[53]*p[54]*h11*h12*h31*h7/(h15 + ca.sqrt(h10 + 4.0*ca.sqrt(((h31)*(h31)) + h5))) - h23 - h25 + h4*yp[12]*(h2*(p[32] - h27) + h29))


def _outputs(t, y, yp, p, u):
    w0 = -p[4] + p[7]
    w1 = ((w0)*(w0))
    w2 = -p[5] + p[8]
    w3 = ((w2)*(w2))
    w4 = -p[6] + p[9]
    w5 = ((w4)*(w4))
    w6 = w1 + w3 + w5
    w7 = ca.sqrt(w6)
    w8 = y[2] + w7
    w9 = -p[31] + w8
    w10 = -w9
    w11 = -p[32] + w9
    w12 = (1.0/(w6))
    w13 = w12*w2
    w14 = w0*w13
    w15 = w1*w12
    w16 = w12*w3
    w17 = w15 + w16
    w18 = (1.0/(w17))
    w19 = w5/((w6)*(w6))
    w20 = w18*w19
    w21 = w0*w2*w20 - w14*w18 + w14
    w22 = w15*w18
    w23 = w18*w3
    w24 = w19*w23
    w25 = w16 + w22 + w24
    w26 = w13*w4
    w27 = (1.0/ca.sqrt(w17))
    w28 = w15*w27 + w16*w27
    w29 = w27*w28
    w30 = -w26*w29 + w26
    w31 = ((y[4])*(y[4]))
    w32 = -p[4]
    w33 = p[21] + w32
    w34 = -p[6]
    w35 = p[23] + w34
    w36 = 0.0
    w37 = 0.0
    w38 = p[28] + w32
    w39 = y[4]*w38
    w40 = p[30] + w34
    w41 = -y[4]*w21*w40 + w30*w39
    w42 = p[29] - p[5]
    w43 = y[4]*w21*w42 - w25*w39
    w44 = y[4]*w25*w40 - y[4]*w30*w42
    w45 = (1.0/(w7))
    w46 = w0*w45
    w47 = w4*w45
    w48 = w2*w45
    w49 = w41*w48
    w50 = w0*w12*w4
    w51 = -w29*w50 + w50
    w52 = w1*w20 + w15 + w16*w18
    w53 = y[2]*y[4]
    w54 = w4*w53/((w6)**((3.0/2.0)))
    w55 = w23*w54
    w56 = y[5]*w46 + w1*w18*w54 + w55
    w57 = w12*w5 + ((w28)*(w28))
    w58 = w46*w53
    w59 = y[5]*w4*w45 - w29*w58
    w60 = ((y[2])*(y[2]))*w31
    w61 = w27*w58
    w62 = w27*w44
    w63 = w27*w41
    w64 = ((y[3])*(y[3]))
    w65 = p[14] - p[1]
    w66 = p[16] - p[3]
    w67 = ca.cos(y[1])
    w68 = ca.sin(y[1])
    w69 = p[6] - w33*w68 + w35*w67
    w70 = w51*w67
    w71 = -w52*w68 + w70
    w72 = -w21*w68 + w30*w67
    w73 = w51*w68
    w74 = w57*w67 - w73
    w75 = y[2]*(w4*w45*w67 - w46*w68) + p[6] + w38*w71 + w40*w74 + w42*w72
    w76 = ca.cos(y[0])
    w77 = ca.sin(y[0])
    w78 = p[3] - w65*w77 + w66*w76
    w79 = ca.atan2(0.0, w76)
    w80 = ca.atan2(0.0, w67)
    w81 = w52*w67 + w73
    w82 = y[5]*p[40]
    E_mech = ((1.0/2.0))*y[4]*(y[4]*p[25]*((w21)*(w21)) + y[4]*p[26]*((w25)*(w25)) + y[4]*p[27]*((w30)*(w30))) + ((1.0/2.0))*p[19]*w31 + p[17]*p[0]*w69 + ((1.0/2.0))*p[17]*(w31*((w33)*(w33)) + w31*((w35)*(w35))) + p[24]*p[0]*w75 + ((1.0/2.0))*p[24]*(((y[5])*(y[5])) + y[5]*w49 + y[5]*(w36*w46 + w37*w47) + y[5]*(w43*w47 + w44*w46 + w49) + w22*w60 + w24*w60 - w26*w27*w53*(w46*w63 - w48*w62) + ((w36)*(w36)) + w36*w55 + w36*w56 + w36*(w21*w41 + w43*w51 + w44*w52) + ((w37)*(w37)) + w37*w59 + w37*(w30*w41 + w43*w57 + w44*w51) + ((w41)*(w41)) + w41*(w21*w36 + w30*w37) + ((w43)*(w43)) + w43*w59 + w43*(w36*w51 + w37*w57) + ((w44)*(w44)) + w44*w56 + w44*(w36*w52 + w37*w51) - w61*(-w27*w36*w50 + w28*w37) - w61*(-w26*w63 + w28*w43 - w50*w62)) + ((1.0/2.0))*p[12]*w64 + p[10]*p[0]*w78 + ((1.0/2.0))*p[10]*(w64*((w65)*(w65)) + w64*((w66)*(w66))) + p[39]*_RampIntegral(w10, p[41]) + p[39]*_RampIntegral(w11, p[41])
    h0 = ((p[33])*(p[33]))
    h1 = ((1.0/4.0))*3.141592653589793
    h2 = h1*(-((p[34])*(p[34])) + h0)
    h3 = -y[5]*p[36]/ca.sqrt(((y[5])*(y[5])) + ((p[46])*(p[46]))) - y[5]*p[37] + ((1.0/4.0))*3.141592653589793*h0*y[11] - h2*y[12]
    h4 = -y[10]
    h5 = p[44] + h4
    h6 = ca.sqrt(2.0)
    h7 = (1.0/(p[43]))
    h8 = ca.sqrt(h7)
    h9 = ((p[45])*(p[45]))
    h10 = -h4 - y[11]
    h11 = _Ramp(u[0], p[55]) - _Ramp(u[0] - 1.0, p[55])
    h12 = 2.0*((p[56])*(p[56]))*((p[53])*(p[53]))*((p[54])*(p[54]))*h7
    h13 = ((h11)*(h11))*h12
    h14 = p[53]*p[54]*h6*h8
    h15 = p[56]*h14
    h16 = h11*h15
    h17 = -p[44] + y[11]
    h18 = _Ramp(-u[0], p[55]) - _Ramp(-u[0] - 1.0, p[55])
    h19 = h12*((h18)*(h18))
    h20 = h15*h18
    h21 = 2.0*h14
    h22 = -h4 - y[12]
    h23 = -p[44] + y[12]
    h24 = p[57] - p[44]
    h25 = (1.0/(p[42]))
    h26 = h25*y[10]
    h27 = h25*y[11]
    h28 = y[2] - p[31] + ca.sqrt(((-p[4] + p[7])*(-p[4] + p[7])) + ((-p[5] + p[8])*(-p[5] + p[8])) + ((-p[6] + p[9])*(-p[6] + p[9])))
    h29 = p[48] + p[35]
    h30 = h25*y[12]
    F_P1 = h3
    return ca.vertcat(p[1] + w65*w76 + w66*w77, p[15], w78, w79, ca.asin(w77), w79, p[4] + w33*w67 + w35*w68, p[22], w69, w80, ca.asin(w68), w80, y[2]*(w46*w67 + w47*w68) + p[4] + w38*w81 + w40*(w57*w68 + w70) + w42*(w21*w67 + w30*w68), y[2]*w48 + p[5] + w21*w38 + w25*w42 + w30*w40, w75, ca.atan2(w21, w81), -ca.asin(w71), ca.atan2(w72, w74), w8, _Ramp(p[39]*_Ramp(w10, p[41]) - w82*_Fade(w10, p[41]), 1.0) - _Ramp(p[39]*_Ramp(w11, p[41]) + w82*_Fade(w11, p[41]), 1.0), y[0], p[49], y[10], p[51]*_Ramp(-p[50] - h5, p[52]), 2.0*p[53]*p[54]*h10*h11*h6*h8/(h16 + ca.sqrt(h13 + 4.0*ca.sqrt(((h10)*(h10)) + h9))) - h17*h18*h21/(h20 + ca.sqrt(h19 + 4.0*ca.sqrt(((h17)*(h17)) + h9))), 2.0*p[53]*p[54]*h18*h22*h6*h8/(h20 + ca.sqrt(h19 + 4.0*ca.sqrt(((h22)*(h22)) + h9))) - h11*h21*h23/(h16 + ca.sqrt(h13 + 4.0*ca.sqrt(((h23)*(h23)) + h9))), p[58]*_Ramp(-h24 - y[11], p[52]), p[58]*_Ramp(-h24 - y[12], p[52]), -p[49]*h5, y[11], y[12], h3, E_mech + p[47]*p[42]*(-h26 + ca.exp(h26) - 1.0) + p[42]*(h2*(p[32] - h28) + h29)*(-h30 + ca.exp(h30) - 1.0) + p[42]*(h0*h1*h28 + h29)*(-h27 + ca.exp(h27) - 1.0))


def symbols():
    """Fresh SX symbols t, y, yp, p, u of the right sizes."""
    return (ca.SX.sym('t'), ca.SX.sym('y', 13), ca.SX.sym('yp', 13),
            ca.SX.sym('p', 59), ca.SX.sym('u', 1))


def residual_expr(t, y, yp, p, u):
    """Residual as an SX expression of SX arguments (for building DAEs)."""
    return _residual(t, y, yp, p, u)


def outputs_expr(t, y, yp, p, u):
    return _outputs(t, y, yp, p, u)


def build():
    """CasADi Functions: residual(t, y, yp, p, u), iteration_matrix(t, y, yp, p, u, c)
    = dF/dy + c dF/dyp, outputs(t, y, yp, p, u).  Orders as in the numba module."""
    t, y, yp, p, u = symbols()
    c = ca.SX.sym('c')
    res = _residual(t, y, yp, p, u)
    J = ca.jacobian(res, y) + c * ca.jacobian(res, yp)
    names = ['t', 'y', 'yp', 'p', 'u']
    return {
        'residual': ca.Function('residual', [t, y, yp, p, u], [res], names, ['res']),
        'iteration_matrix': ca.Function('iteration_matrix', [t, y, yp, p, u, c], [J],
                                        names + ['c'], ['J']),
        'outputs': ca.Function('outputs', [t, y, yp, p, u], [_outputs(t, y, yp, p, u)],
                               names, ['out']),
    }
