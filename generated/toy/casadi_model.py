# dualsteer-generated model=toy source-hash=a1febf7adc6180f444e3 sympy=1.14.0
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
    w104 = -w103
    w105 = y[5]*p[40]
    w106 = ((p[33])*(p[33]))
    w107 = ((1.0/4.0))*3.141592653589793
    w108 = w107*(-((p[34])*(p[34])) + w106)
    w109 = -p[32] + w103
    w110 = (-y[5]*p[36]/ca.sqrt(((y[5])*(y[5])) + ((p[46])*(p[46]))) - y[5]*p[37] + ((1.0/4.0))*3.141592653589793*y[11]*w106 - y[12]*w108 + _Ramp(p[39]*_Ramp(w104, p[41]) - w105*_Fade(w104, p[41]), 1.0) - _Ramp(p[39]*_Ramp(w109, p[41]) + w105*_Fade(w109, p[41]), 1.0))/ca.sqrt(((y[2])*(y[2])) + 2.0*y[2]*w15 + w14)
    w111 = y[2]*w110 + w110*w15
    w112 = -w68
    w113 = -w62
    w114 = -w54*w62 + w71
    w115 = -w60
    w116 = w12*w16
    w117 = w116*w70 + w64*w99 + w65*w74
    w118 = y[5]*w26
    w119 = -y[10]
    w120 = (1.0/(p[42]))
    w121 = ((p[45])*(p[45]))
    w122 = -y[11] - w119
    w123 = _Ramp(u[0], p[55]) - _Ramp(u[0] - 1.0, p[55])
    w124 = (1.0/(p[43]))
    w125 = 2.0*((p[56])*(p[56]))*((p[53])*(p[53]))*((p[54])*(p[54]))*w124
    w126 = ((w123)*(w123))*w125
    w127 = ca.sqrt(2.0)
    w128 = ca.sqrt(w124)
    w129 = p[53]*p[54]*w127*w128
    w130 = p[56]*w129
    w131 = w123*w130
    w132 = 2.0*w129
    w133 = w122*w123*w132/(w131 + ca.sqrt(w126 + 4.0*ca.sqrt(w121 + ((w122)*(w122)))))
    w134 = -y[12] - w119
    w135 = _Ramp(-u[0], p[55]) - _Ramp(-u[0] - 1.0, p[55])
    w136 = w125*((w135)*(w135))
    w137 = w130*w135
    w138 = w132*w135
    w139 = w134*w138/(w137 + ca.sqrt(w136 + 4.0*ca.sqrt(w121 + ((w134)*(w134)))))
    w140 = -y[12]
    w141 = p[38]*(y[11] + w140)
    w142 = p[57] - p[44]
    w143 = w106*w107
    w144 = p[48] + p[35]
    w145 = -p[44] + y[11]
    w146 = -p[44] - w140
    return ca.vertcat(-yp[0] + y[3], p[6] + w0 + w1*w2 + w21 - w6, y[2]*w22 + p[4] + w15*w22 + w23 + w3, y[3]*w24 + w28, y[5]*w22 + y[4]*w21 + y[3]*w30, p[10]*p[0]*(-w2*w31 - w32*w5) + p[10]*(-w31*w34 - w34*w35) - y[8]*w24 - y[9]*w30 + yp[3]*(p[12] + p[10]*(((w32)*(w32)) + ((w35)*(w35)))), y[7]*p[24]*w117 + y[6]*(p[19] + p[17]*(((w37)*(w37)) + ((w40)*(w40))) + p[25]*((w50)*(w50)) + p[26]*((w54)*(w54)) + p[27]*((w59)*(w59)) + p[24]*(((w64)*(w64)) + ((w70)*(w70)) + ((w74)*(w74)))) + p[17]*p[0]*(-w18*w39 - w37*w8) + p[17]*(-w39*w76 - w40*w76) + p[24]*p[0]*(-w114*(w18*w92 - w8*w98) - w56*w66*(w18*w57 + w56*w8*w91) + w64*(w18*w59 - w50*w8) - w69*(w18*w95 - w8*w92) - w73*w8) + p[24]*(w100*w74 + w64*w90 + w70*w97) - y[8]*w27 - y[9]*w21 - w111*(w116*(w112*w50 - w115*w54 - w69) + w65*(-w112*w59 + w113*w54 - w114) + w99*(-w113*w50 + w115*w59 + w64)) + w50*(-p[26]*w54*w59*w75 + p[27]*w54*w59*w75) + w54*(p[25]*w102 - p[27]*w102) + w59*(-p[25]*w101*w54 + p[26]*w50*w54*w75), y[7]*p[24]*(w46 + w94) + y[6]*p[24]*w117 + p[24]*p[0]*w20 + p[24]*(w100*w65 + w116*w97 + w90*w99) - y[8]*w20 - y[9]*w22 - w111, y[7]*w20 + y[4]*w118 + y[4]*(y[4]*(y[2]*w19 + w15*w19) + w118) + y[6]*w27 + yp[3]*w24 + w29*w33, y[7]*w22 + y[4]*w25 + y[4]*w28 + y[6]*w21 + yp[3]*w30 + w24*w33, -p[49] + p[47]*yp[10]*w120 + p[51]*_Ramp(-p[50] - p[44] - w119, p[52]) + w133 + w139, y[5]*w143 - p[58]*_Ramp(-y[11] - w142, p[52]) + yp[11]*w120*(w103*w143 + w144) - w133 + w138*w145/(w137 + ca.sqrt(w136 + 4.0*ca.sqrt(w121 + ((w145)*(w145))))) + w141, -y[5]*w108 - p[58]*_Ramp(-y[12] - w142, p[52]) + 2.0*p[53]*p[54]*w123*w127*w128*w146/(w131 + ca.sqrt(w126 + 4.0*ca.sqrt(w121 + ((w146)*(w146))))) + yp[12]*w120*(-w108*w109 + w144) - w139 - w141)


def _outputs(t, y, yp, p, u):
    w0 = p[14] - p[1]
    w1 = ca.cos(y[0])
    w2 = p[16] - p[3]
    w3 = ca.sin(y[0])
    w4 = p[3] - w0*w3 + w1*w2
    w5 = ca.atan2(0.0, w1)
    w6 = -p[4]
    w7 = p[21] + w6
    w8 = ca.cos(y[1])
    w9 = -p[6]
    w10 = p[23] + w9
    w11 = ca.sin(y[1])
    w12 = p[6] + w10*w8 - w11*w7
    w13 = ca.atan2(0.0, w8)
    w14 = -p[4] + p[7]
    w15 = ((w14)*(w14))
    w16 = -p[5] + p[8]
    w17 = ((w16)*(w16))
    w18 = -p[6] + p[9]
    w19 = ((w18)*(w18))
    w20 = w15 + w17 + w19
    w21 = ca.sqrt(w20)
    w22 = (1.0/(w21))
    w23 = w11*w22
    w24 = p[28] + w6
    w25 = (1.0/(w20))
    w26 = w18*w25
    w27 = w14*w26
    w28 = w15*w25
    w29 = w17*w25
    w30 = w28 + w29
    w31 = (1.0/ca.sqrt(w30))
    w32 = w28*w31 + w29*w31
    w33 = w31*w32
    w34 = -w27*w33 + w27
    w35 = w11*w34
    w36 = (1.0/(w30))
    w37 = w15*w36
    w38 = w19/((w20)*(w20))
    w39 = w28 + w29*w36 + w37*w38
    w40 = w35 + w39*w8
    w41 = p[29] - p[5]
    w42 = w16*w26
    w43 = -w33*w42 + w42
    w44 = w14*w16
    w45 = w25*w44
    w46 = w36*w38
    w47 = -w36*w45 + w44*w46 + w45
    w48 = p[30] + w9
    w49 = w19*w25 + ((w32)*(w32))
    w50 = w34*w8
    w51 = w28*w36
    w52 = w17*w46
    w53 = w29 + w51 + w52
    w54 = w16*w22
    w55 = -w11*w39 + w50
    w56 = -w11*w47 + w43*w8
    w57 = -w35 + w49*w8
    w58 = y[2]*(-w14*w23 + w18*w22*w8) + p[6] + w24*w55 + w41*w56 + w48*w57
    w59 = y[2] + w21
    w60 = -p[31] + w59
    w61 = -p[32] + w60
    w62 = y[5]*p[40]
    w63 = -w60
    w64 = -y[10]
    w65 = p[44] + w64
    w66 = ca.sqrt(2.0)
    w67 = (1.0/(p[43]))
    w68 = ca.sqrt(w67)
    w69 = ((p[45])*(p[45]))
    w70 = -y[11] - w64
    w71 = _Ramp(u[0], p[55]) - _Ramp(u[0] - 1.0, p[55])
    w72 = 2.0*((p[56])*(p[56]))*((p[53])*(p[53]))*((p[54])*(p[54]))*w67
    w73 = ((w71)*(w71))*w72
    w74 = p[53]*p[54]*w66*w68
    w75 = p[56]*w74
    w76 = w71*w75
    w77 = -p[44] + y[11]
    w78 = _Ramp(-u[0], p[55]) - _Ramp(-u[0] - 1.0, p[55])
    w79 = w72*((w78)*(w78))
    w80 = w75*w78
    w81 = 2.0*w74
    w82 = -y[12] - w64
    w83 = -p[44] + y[12]
    w84 = p[57] - p[44]
    w85 = ((y[5])*(y[5]))
    w86 = ((p[33])*(p[33]))
    w87 = ((1.0/4.0))*3.141592653589793
    w88 = w87*(-((p[34])*(p[34])) + w86)
    w89 = ((y[4])*(y[4]))
    w90 = 0.0
    w91 = 0.0
    w92 = y[4]*w24
    w93 = -y[4]*w47*w48 + w43*w92
    w94 = y[4]*w41*w47 - w53*w92
    w95 = -y[4]*w41*w43 + y[4]*w48*w53
    w96 = w14*w22
    w97 = w18*w22
    w98 = w54*w93
    w99 = y[2]*y[4]
    w100 = w18*w99/((w20)**((3.0/2.0)))
    w101 = w100*w17*w36
    w102 = y[5]*w96 + w100*w37 + w101
    w103 = w96*w99
    w104 = y[5]*w18*w22 - w103*w33
    w105 = ((y[2])*(y[2]))*w89
    w106 = w103*w31
    w107 = w31*w95
    w108 = w31*w93
    w109 = ((y[3])*(y[3]))
    w110 = (1.0/(p[42]))
    w111 = y[10]*w110
    w112 = y[11]*w110
    w113 = p[48] + p[35]
    w114 = y[12]*w110
    return ca.vertcat(p[1] + w0*w1 + w2*w3, p[15], w4, w5, ca.asin(w3), w5, p[4] + w10*w11 + w7*w8, p[22], w12, w13, ca.asin(w11), w13, y[2]*(w14*w22*w8 + w18*w23) + p[4] + w24*w40 + w41*(w11*w43 + w47*w8) + w48*(w11*w49 + w50), y[2]*w54 + p[5] + w24*w47 + w41*w53 + w43*w48, w58, ca.atan2(w47, w40), -ca.asin(w55), ca.atan2(w56, w57), w59, -_Ramp(p[39]*_Ramp(w61, p[41]) + w62*_Fade(w61, p[41]), 1.0) + _Ramp(p[39]*_Ramp(w63, p[41]) - w62*_Fade(w63, p[41]), 1.0), p[49], y[10], p[51]*_Ramp(-p[50] - w65, p[52]), 2.0*p[53]*p[54]*w66*w68*w70*w71/(w76 + ca.sqrt(w73 + 4.0*ca.sqrt(w69 + ((w70)*(w70))))) - w77*w78*w81/(w80 + ca.sqrt(w79 + 4.0*ca.sqrt(w69 + ((w77)*(w77))))), 2.0*p[53]*p[54]*w66*w68*w78*w82/(w80 + ca.sqrt(w79 + 4.0*ca.sqrt(w69 + ((w82)*(w82))))) - w71*w81*w83/(w76 + ca.sqrt(w73 + 4.0*ca.sqrt(w69 + ((w83)*(w83))))), p[58]*_Ramp(-y[11] - w84, p[52]), p[58]*_Ramp(-y[12] - w84, p[52]), -p[49]*w65, y[11], y[12], -y[5]*p[36]/ca.sqrt(((p[46])*(p[46])) + w85) - y[5]*p[37] + ((1.0/4.0))*3.141592653589793*y[11]*w86 - y[12]*w88, y[0], ((1.0/2.0))*y[4]*(y[4]*p[25]*((w47)*(w47)) + y[4]*p[26]*((w53)*(w53)) + y[4]*p[27]*((w43)*(w43))) + ((1.0/2.0))*p[19]*w89 + p[17]*p[0]*w12 + ((1.0/2.0))*p[17]*(((w10)*(w10))*w89 + ((w7)*(w7))*w89) + p[24]*p[0]*w58 + ((1.0/2.0))*p[24]*(y[5]*w98 + y[5]*(w90*w96 + w91*w97) + y[5]*(w94*w97 + w95*w96 + w98) + w101*w90 + w102*w90 + w102*w95 + w104*w91 + w104*w94 + w105*w51 + w105*w52 - w106*(-w27*w31*w90 + w32*w91) - w106*(-w107*w27 - w108*w42 + w32*w94) - w31*w42*w99*(-w107*w54 + w108*w96) + w85 + ((w90)*(w90)) + w90*(w34*w94 + w39*w95 + w47*w93) + ((w91)*(w91)) + w91*(w34*w95 + w43*w93 + w49*w94) + ((w93)*(w93)) + w93*(w43*w91 + w47*w90) + ((w94)*(w94)) + w94*(w34*w90 + w49*w91) + ((w95)*(w95)) + w95*(w34*w91 + w39*w90)) + ((1.0/2.0))*p[12]*w109 + p[10]*p[0]*w4 + ((1.0/2.0))*p[10]*(((w0)*(w0))*w109 + w109*((w2)*(w2))) + p[47]*p[42]*(-w111 + ca.exp(w111) - 1.0) + p[39]*_RampIntegral(w61, p[41]) + p[39]*_RampIntegral(w63, p[41]) + p[42]*(w113 - w61*w88)*(-w114 + ca.exp(w114) - 1.0) + p[42]*(w113 + w60*w86*w87)*(-w112 + ca.exp(w112) - 1.0))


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
