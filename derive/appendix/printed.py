"""The printed equations, verbatim from the OCR'd thesis text (sen = sine).

Extracted once from shared/seed/000_ab7580bf32ca3fde.txt: each entry is the text
between the $$ delimiters of its display, untouched (layout, wrapping and all).
``tests/test_appendix.py`` checks that each still stands in the seed, byte for byte.
"""

PRINTED = {
    '4.12': r'''\psi_{12} = \text{sen}^{-1}\left(\frac{a_{22}\text{sen}(\psi_{21}) + a_{23}\text{sen}(\psi_{21} + \psi_{22}) - a_{12}\text{sen}(\psi_{11})}{a_{13}}\right) - \psi_{11}, \quad (4.12)''',
    '4.13': r'''\psi_{22} = \text{cos}^{-1}\left(\frac{\varepsilon\zeta \pm \sqrt{(\varepsilon^2\zeta^2 - (\zeta^2 + \kappa^2)(\varepsilon^2 - \kappa^2))}}{\zeta^2 + \kappa^2}\right) - \psi_{21}, \quad (4.13)''',
    '4.14': r'''\zeta = a_{21} - a_{11} + a_{22}\cos(\psi_{21}) - a_{12}\cos(\psi_{11}), \quad (4.14)''',
    '4.15': r'''\kappa = a_{22}\sin(\psi_{21}) - a_{12}\sin(\psi_{11}), \quad (4.15)''',
    '4.16': r'''\varepsilon = \frac{a_{13}^2 - a_{23}^2 - (\zeta^2 + \kappa^2)}{2a_{23}}. \quad (4.16)''',
    '4.24': r'''\psi_{i1} = \cos^{-1} \left(\frac{\Upsilon_i \Gamma_i \pm \sqrt{\Upsilon_i^2 \Gamma_i^2 - (\Gamma_i^2 + \Theta_i^2)(\Upsilon_i^2 - \Theta_i^2)}}{\Gamma_i^2 + \Theta_i^2} \right), \quad (4.24)''',
    '4.25': r'''\Gamma_i = 2a_{i2} {}^0x_{i3ORG} - 2a_{i1}a_{i2}, \quad (4.25)''',
    '4.26': r'''\Theta_i = 2 {}^0y_{i3ORG} a_{i2}, \quad (4.26)''',
    '4.27': r'''\Upsilon_i = a_{i2}^2 + ({}^0x_{i3ORG} - a_{i1})^2 + {}^0y_{i3ORG}^2 - a_{i3}^2. \quad (4.27)''',
    '4.28': r'''\tilde{\mathbf{q}} = \begin{bmatrix} \psi_{11} \\ \psi_{21} \\ \psi_{12} \\ \psi_{22} \end{bmatrix} = \begin{bmatrix} \cos^{-1} \left(\frac{r_1 \Gamma_1 \pm \sqrt{r_1^2 \Gamma_1^2 - (\Gamma_1^2 + \theta_1^2)(r_1^2 - \theta_1^2)}}{\Gamma_1^2 + \theta_1^2} \right) \\ \cos^{-1} \left(\frac{r_2 \Gamma_2 \pm \sqrt{r_2^2 \Gamma_2^2 - (\Gamma_2^2 + \theta_2^2)(r_2^2 - \theta_2^2)}}{\Gamma_2^2 + \theta_2^2} \right) \\ \sin^{-1} \left(\frac{a_{22} \sin(\psi_{21}) + a_{23} \sin(\psi_{21} + \psi_{22}) - a_{12} \sin(\psi_{11})}{a_{13}} \right) - \psi_{11} \\ \cos^{-1} \left(\frac{\varepsilon \zeta \pm \sqrt{(\varepsilon^2 \zeta^2 - (\zeta^2 + \kappa^2)(\varepsilon^2 - \kappa^2))}}{\zeta^2 + \kappa^2} \right) - \psi_{21} \end{bmatrix}. \quad (4.28)''',
    '5.40': r'''\begin{aligned} \frac{d}{dt} \left(\frac{\partial L}{\partial \dot{q}_{i1}} \right) - \frac{\partial L}{\partial q_{i1}} = & \left(\frac{1}{12} m_{i2} a_{i2}^2 + m_{i2} a_{i2g}^2 + m_{i3} a_{i2}^2 + m_{i3} a_{i3g}^2 + \right. \\ & 2m_{i3} a_{i2} a_{i3g} \cos(\psi_{i2}) \Big) \ddot{\psi}_{i1} + (m_{i3} a_{i3g}^2 + m_{i3} a_{i2} a_{i3g} \cos(\psi_{i2})) \ddot{\psi}_{i2}, \\ & \left. - m_{i3} a_{i2} a_{i3g} \sin(\psi_{i2}) (2\dot{\psi}_{i1} + \dot{\psi}_{i2}^2) = \tau_{i1} \right. \end{aligned} \quad (5.40)''',
    '5.41': r'''\begin{aligned} \frac{d}{dt} \left(\frac{\partial L}{\partial \dot{q}_{i2}} \right) - \frac{\partial L}{\partial q_{i2}} = & (m_{i3} a_{i3g}^2 + m_{i3} a_{i2} a_{i3g} \cos(\psi_{i2})) \ddot{\psi}_{i1} + (m_{i3} a_{i3g}^2 + \\ & \frac{1}{12} m_{i3} a_{i3}^2 + m_{i3} a_{i3g}^2) \ddot{\psi}_{i2} + m_{i3} a_{i2} a_{i3g} \sin(\psi_{i2}) \dot{\psi}_{i1}^2 = \tau_{i2} \end{aligned} \quad (5.41)''',
    '5.55/k11': r'''k_{11}(\tilde{\mathbf{q}}) = -a_{13}\text{sen}(\psi_{11} + \psi_{12}) - a_{12}\text{sen}(\psi_{11});''',
    '5.55/k12': r'''k_{12}(\tilde{\mathbf{q}}) = a_{23}\text{sen}(\psi_{21} + \psi_{22}) + a_{22}\text{sen}(\psi_{21});''',
    '5.55/k13': r'''k_{13}(\tilde{\mathbf{q}}) = -a_{13}\text{sen}(\psi_{11} + \psi_{12});''',
    '5.55/k14': r'''k_{14}(\tilde{\mathbf{q}}) = a_{23}\text{sen}(\psi_{21} + \psi_{22});''',
    '5.55/k21': r'''k_{21}(\tilde{\mathbf{q}}) = a_{13}\text{cos}(\psi_{11} + \psi_{12}) + a_{12}\text{cos}(\psi_{11});''',
    '5.55/k22': r'''k_{22}(\tilde{\mathbf{q}}) = -a_{13}\text{cos}(\psi_{21} + \psi_{22}) - a_{22}\text{cos}(\psi_{21});''',
    '5.55/k23': r'''k_{23}(\tilde{\mathbf{q}}) = a_{13}\text{cos}(\psi_{11} + \psi_{12});''',
    '5.55/k24': r'''k_{24}(\tilde{\mathbf{q}}) = -a_{23}\text{cos}(\psi_{21} + \psi_{22}),''',
    'A.1': r'''\tilde{d}_{11}(\tilde{\mathbf{q}}) = (a_{12}^2 m_{12})/12 + a_{12g}^2 m_{12} + a_{12}^2 m_{13} + a_{13g}^2 m_{13} + 2a_{12} a_{13g} m_{13} \cos(\psi_{12}) \quad (\text{A.1})''',
    'A.2': r'''\tilde{d}_{12}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.2})''',
    'A.3': r'''\tilde{d}_{13}(\tilde{\mathbf{q}}) = m_{13} a_{13g}^2 + a_{12} m_{13} \cos(\psi_{12}) a_{13g} \quad (\text{A.3})''',
    'A.4': r'''\tilde{d}_{14}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.4})''',
    'A.5': r'''\tilde{d}_{21}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.5})''',
    'A.6': r'''\tilde{d}_{22}(\tilde{\mathbf{q}}) = (a_{22}^2 m_{22})/12 + a_{22g}^2 m_{22} + a_{22}^2 m_{23} + a_{23g}^2 m_{23} + 2a_{22} a_{23g} m_{23} \cos(\psi_{22}) \quad (\text{A.6})''',
    'A.7': r'''\tilde{d}_{23}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.7})''',
    'A.8': r'''\tilde{d}_{24}(\tilde{\mathbf{q}}) = m_{23} a_{23g}^2 + a_{22} m_{23} \cos(\psi_{22}) a_{23g} \quad (\text{A.8})''',
    'A.9': r'''\tilde{d}_{31}(\tilde{\mathbf{q}}) = m_{13} a_{13g}^2 + a_{12} m_{13} \cos(\psi_{12}) a_{13g} \quad (\text{A.9})''',
    'A.10': r'''\tilde{d}_{32}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.10})''',
    'A.11': r'''\tilde{d}_{33}(\tilde{\mathbf{q}}) = (m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2 \quad (\text{A.11})''',
    'A.12': r'''\tilde{d}_{34}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.12})''',
    'A.13': r'''\tilde{d}_{41}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.13})''',
    'A.14': r'''\tilde{d}_{42}(\tilde{\mathbf{q}}) = m_{23}a_{23g}^2 + a_{22}m_{23}\cos(\psi_{22})a_{23g} \quad (\text{A.14})''',
    'A.15': r'''\tilde{d}_{43}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.15})''',
    'A.16': r'''\tilde{d}_{44}(\tilde{\mathbf{q}}) = (m_{23}a_{23}^2)/12 + m_{23}a_{23g}^2 \quad (\text{A.16})''',
    'A.17': r'''\tilde{c}_{11}(\tilde{\mathbf{q}}) = (-2)a_{12}a_{13g}\frac{d\psi_{12}}{dt}m_{13}\text{sen}(\psi_{12}) \quad (\text{A.17})''',
    'A.18': r'''\tilde{c}_{12}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.18})''',
    'A.19': r'''\tilde{c}_{13}(\tilde{\mathbf{q}}) = -a_{12}a_{13g}\frac{d\psi_{12}}{dt}m_{13}\text{sen}(\psi_{12}) \quad (\text{A.19})''',
    'A.20': r'''\tilde{c}_{14}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.20})''',
    'A.21': r'''\tilde{c}_{21}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.21})''',
    'A.22': r'''\tilde{c}_{22}(\tilde{\mathbf{q}}) = (-2)a_{22}a_{23g}\frac{d\psi_{22}}{dt}m_{23}\text{sen}(\psi_{22}) \quad (\text{A.22})''',
    'A.23': r'''\tilde{c}_{23}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.23})''',
    'A.24': r'''\tilde{c}_{24}(\tilde{\mathbf{q}}) = -a_{22}a_{23g}\frac{d\psi_{22}}{dt}m_{23}\text{sen}(\psi_{22}) \quad (\text{A.24})''',
    'A.25': r'''\tilde{c}_{31}(\tilde{\mathbf{q}}) = a_{12}a_{13g}\frac{d\psi_{11}}{dt}m_{13}\text{sen}(\psi_{12}) \quad (\text{A.25})''',
    'A.26': r'''\tilde{c}_{32}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.26})''',
    'A.27': r'''\tilde{c}_{33}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.27})''',
    'A.28': r'''\tilde{c}_{34}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.28})''',
    'A.29': r'''\tilde{c}_{41}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.29})''',
    'A.30': r'''\tilde{c}_{42}(\tilde{\mathbf{q}}) = a_{22}a_{23g} \frac{d\psi_{21}}{dt} m_{23} \text{sen}(\psi_{22}) \quad (\text{A.30})''',
    'A.31': r'''\tilde{c}_{43}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.31})''',
    'A.32': r'''\tilde{c}_{44}(\tilde{\mathbf{q}}) = 0 \quad (\text{A.32})''',
    'B.1': r'''\begin{aligned}
d_{11}(\tilde{\mathbf{q}}) = & (a_{12}^2 m_{12})/12 + a_{12g}^2 m_{12} + a_{12}^2 m_{13} + a_{13g}^2 m_{13} \\
& - ((8a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + 8a_{12} \text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))(a_{13g}^2 m_{13} \\
& + a_{12} a_{13g} m_{13} \cos(\psi_{12}) - ((a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{12} \text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))) \\
& ((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2)) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} \\
& - \psi_{22}))) / \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) - ((a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} \\
& - \psi_{22}) + a_{12} \text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))(m_{13} a_{13g}^2 + \\
& a_{12} m_{13} \cos(\psi_{12}) a_{13g}) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + 2a_{12} a_{13g} m_{13} \cos(\psi_{12}) + \\
& (20a_{12} \text{sen}(\psi_{12})^2 ((m_{23} a_{23}^2)/12 + m_{23} a_{23g}^2)) / (23a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})^2)
\end{aligned} \tag{B.1}''',
    'B.2': r'''\begin{aligned}
d_{12}(\tilde{\mathbf{q}}) = & (a_{12} \text{sen}(\psi_{12})(m_{23} a_{23g}^2 + a_{22} m_{23} \cos(\psi_{22}) a_{23g})) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (16 \text{sen}(\psi_{22})(a_{13g}^2 m_{13} + a_{12} a_{13g} m_{13} \cos(\psi_{12}) - ((a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + \\
& a_{12} \text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))) ((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2)) / (a_{13} \text{sen}(\psi_{11} \\
& + \psi_{12} - \psi_{21} - \psi_{22}))) / (25 \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (a_{12} \text{sen}(\psi_{12}) ((m_{23} a_{23}^2)/12 \\
& + m_{23} a_{23g}^2) (200a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + 200a_{22} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21}))) / (23a_{23} \text{sen}(\psi_{11} + \\
& \psi_{12} - \psi_{21} - \psi_{22})^2)
\end{aligned} \tag{B.2}''',
    'B.3': r'''\begin{aligned}
d_{21}(\tilde{\mathbf{q}}) = & (20 \text{sen}(\psi_{12})(a_{23g}^2 m_{23} \\
& - (((m_{23} a_{23}^2)/12 + m_{23} a_{23g}^2)(a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21})))) / \\
& (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + a_{22} a_{23g} m_{23} \cos(\psi_{22})) / (23 \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - \\
& (a_{22} \text{sen}(\psi_{22})(m_{13} a_{13g}^2 + a_{12} m_{13} \cos(\psi_{12}) a_{13g}) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{22} \text{sen}(\psi_{22}) \\
& (8a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + 8a_{12} \text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))) ((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2)) \\
& / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})^2)
\end{aligned} \tag{B.3}''',
    'B.4': r'''\begin{aligned}
d_{22}(\tilde{\mathbf{q}}) = & (a_{22}^2 m_{22})/12 + a_{22g}^2 m_{22} + a_{22}^2 m_{23} + a_{23g}^2 m_{23} - ((200a_{23} \text{sen}(\psi_{11} + \psi_{12} \\
& - \psi_{21} - \psi_{22}) + 200a_{22} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21}))(a_{23g}^2 m_{23} - (((m_{23} a_{23}^2)/12 + m_{23} a_{23g}^2)(a_{23} \text{sen}(\psi_{11} \\
& + \psi_{12} - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21})))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + a_{22} a_{23g} m_{23} \\
& \cos(\psi_{22})) / (23 \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + 2a_{22} a_{23g} m_{23} \\
& \cos(\psi_{22}) - ((m_{23} a_{23g}^2 + a_{22} m_{23} \cos(\psi_{22}) a_{23g})(a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} \\
& - \psi_{21}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (16a_{22} \text{sen}(\psi_{22})^2 ((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2)) / (25a_{13} \\
& \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})^2)
\end{aligned} \tag{B.4}''',
    'B.5': r'''\begin{aligned}
& c_{11}(\tilde{\mathbf{q}}) \tag{B.5} \\
& = (a_{12}\text{sen}(\psi_{12})((m_{23}a_{23}^2)/12 + m_{23}a_{23g}^2)((a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{12}\text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))) \\
& \quad ((a_{13}\cos(\psi_{11} + \psi_{12})^2(\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))/ (a_{23}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{13}\text{sen}(\psi_{11} \\
& \quad + \psi_{12})^2(\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))/ (a_{23}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))))/ (a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) \\
& \quad - (\cos(\psi_{11} + \psi_{12})(a_{13}\cos(\psi_{11} + \psi_{12})(\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}) + a_{12}\frac{d\psi_{11}}{dt}\cos(\psi_{11}))/ (a_{23}\text{sen}(\psi_{11} + \psi_{12} \\
& \quad - \psi_{21} - \psi_{22})) - (\text{sen}(\psi_{11} + \psi_{12})(a_{12}\frac{d\psi_{11}}{dt}\text{sen}(\psi_{11}) + a_{13}\text{sen}(\psi_{11} + \psi_{12})(\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))/ (a_{23} \\
& \quad \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{12}\text{sen}(\psi_{12})((\cos(\psi_{11} \\
& \quad + \psi_{12})\cos(\psi_{21} + \psi_{22})(\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))/ \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + (\text{sen}(\psi_{11} + \psi_{12})\text{sen}(\psi_{21} + \\
& \quad \psi_{22})(\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))/ \text{sen}(\psi_{11} \\
& \quad + \psi_{12} - \psi_{21} - \psi_{22}))/ (a_{23}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))))/ (a_{23}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - \\
& \quad 2a_{12}a_{13g}\frac{d\psi_{12}}{dt}m_{13}\text{sen}(\psi_{12}) - (a_{13g}^2m_{13} + a_{12}a_{13g}m_{13}\cos(\psi_{12}) - ((a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) \\
& \quad + a_{12}\text{sen}(\psi_{11} - \psi_{21} - \psi_{22})))((m_{13}a_{13}^2)/12 + m_{13}a_{13g}^2))/ (a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})))((\cos(\psi_{21} \\
& \quad + \psi_{22})(a_{13}\cos(\psi_{11} + \psi_{12})(\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}) + a_{12}\frac{d\psi_{11}}{dt}\cos(\psi_{11}))/ (a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) \\
& \quad - ((a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{12}\text{sen}(\psi_{11} - \psi_{21} - \psi_{22})))((\cos(\psi_{11} + \psi_{12})\cos(\psi_{21} + \psi_{22}) \\
& \quad (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))/ \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + (\text{sen}(\psi_{11} + \psi_{12})\text{sen}(\psi_{21} + \psi_{22})(\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))/ \\
& \quad \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))/ (a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (\text{sen}(\psi_{21} + \psi_{22})(a_{12}\frac{d\psi_{11}}{dt} \\
& \quad \text{sen}(\psi_{11}) + a_{13}\text{sen}(\psi_{11} + \psi_{12})(\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))/ (a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (a_{12}\text{sen}(\psi_{12}) \\
& \quad ((a_{23}\cos(\psi_{21} + \psi_{22})^2(\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))/ (a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{23}\text{sen}(\psi_{21} + \psi_{22})^2 \\
& \quad (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))/ \\
& \quad (a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))))/ (a_{23}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) + (a_{12}a_{13g}\frac{d\psi_{12}}{dt}m_{13}\text{sen}(\psi_{12}) \\
& \quad (8a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + 8a_{12}\text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))/ \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) - \\
& \quad (a_{12}a_{13g}\frac{d\psi_{11}}{dt}m_{13}\text{sen}(\psi_{12})(a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{12}\text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))/ \\
& \quad (a_{13}\text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))
\end{aligned}''',
    'B.6': r'''\begin{aligned}
c_{12}(\tilde{\mathbf{q}}) &= (a_{13g}^2 m_{13} + a_{12} a_{13g} m_{13} \cos(\psi_{12})) \tag{B.6} \\
&- ((a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{12} \text{sen}(\psi_{11} - \psi_{21} - \psi_{22}))((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2)) / (a_{13} \\
&\quad \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) ((\cos(\psi_{21} + \psi_{22})(a_{23} \cos(\psi_{21} + \psi_{22})(\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}) + \\
&\quad a_{22} \frac{d\psi_{21}}{dt} \cos(\psi_{21}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (\text{sen}(\psi_{21} + \psi_{22})(a_{22} \frac{d\psi_{21}}{dt} \text{sen}(\psi_{21}) + a_{23} \\
&\quad \text{sen}(\psi_{21} + \psi_{22})(\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (((a_{23} \cos(\psi_{21} + \psi_{22}))^2 (\frac{d\psi_{21}}{dt} + \\
&\quad \frac{d\psi_{22}}{dt})) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{23} \text{sen}(\psi_{21} + \psi_{22}))^2 (\frac{d\psi_{21}}{dt} \\
&\quad + \frac{d\psi_{22}}{dt})) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} \\
&\quad - \psi_{21}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{22} \text{sen}(\psi_{22})) ((\cos(\psi_{11} + \psi_{12}) \cos(\psi_{21} + \psi_{22})) (\frac{d\psi_{11}}{dt} \\
&\quad + \frac{d\psi_{12}}{dt})) / \text{sen}(\psi_{11} + \\
&\quad \psi_{12} - \psi_{21} - \psi_{22}) + (\text{sen}(\psi_{11} + \psi_{12}) \text{sen}(\psi_{21} + \psi_{22})) (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt})) / \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) / \\
&\quad (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) + (a_{12} \text{sen}(\psi_{12})) ((m_{23} a_{23}^2)/12 + m_{23} a_{23g}^2) ((\cos(\psi_{11} + \psi_{12})) (a_{23} \\
&\quad \cos(\psi_{21} + \psi_{22})(\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}) + a_{22} \frac{d\psi_{21}}{dt} \cos(\psi_{21}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (((\cos(\psi_{11} \\
&\quad + \psi_{12}) \cos(\psi_{21} + \psi_{22})(\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt})) / \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + (\text{sen}(\psi_{11} + \psi_{12}) \text{sen}(\psi_{21} + \psi_{22}) \\
&\quad (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt})) / \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} - \\
&\quad \psi_{21}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (\text{sen}(\psi_{11} + \psi_{12})) (a_{22} \frac{d\psi_{21}}{dt} \text{sen}(\psi_{21}) + a_{23} \text{sen}(\psi_{21} + \\
&\quad \psi_{22})(\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{22} \text{sen}(\psi_{22})) ((a_{13} \cos(\psi_{11} + \psi_{12}))^2 (\frac{d\psi_{11}}{dt} \\
&\quad + \frac{d\psi_{12}}{dt})) / (a_{23} \text{sen}(\psi_{11} + \\
&\quad \psi_{12} - \psi_{21} - \psi_{22})) + (a_{13} \text{sen}(\psi_{11} + \psi_{12}))^2 (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt})) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) / (a_{13} \\
&\quad \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} \\
&\quad - \psi_{22}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (16 a_{12} a_{13g} \frac{d\psi_{12}}{dt} m_{13} \text{sen}(\psi_{12}) \text{sen}(\psi_{22})) / (25 \text{sen}(\psi_{11} \\
&\quad + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{12} a_{22} a_{23g} \frac{d\psi_{21}}{dt} m_{23} \text{sen}(\psi_{12}) \text{sen}(\psi_{22})) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))
\end{aligned}''',
    'B.7': r'''\begin{aligned}
c_{21}(\tilde{\mathbf{q}}) = & \tag{B.7} \\
& (a_{23g}^2 m_{23} - (((m_{23} a_{23}^2)/12 + m_{23} a_{23g}^2)(a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} - \\
& \psi_{21})))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + a_{22} a_{23g} m_{23} \cos(\psi_{22}) (((a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) \\
& + a_{12} \text{sen}(\psi_{11} - \psi_{21} - \psi_{22})) (a_{13} \cos(\psi_{11} + \psi_{12}))^2 (\frac{d\psi_{11}}{dt} \\
& + \frac{d\psi_{12}}{dt}))) / (a_{23} \text{sen}(\psi_{11} + \\
& \psi_{12} - \psi_{21} - \psi_{22})) + (a_{13} \text{sen}(\psi_{11} + \psi_{12}))^2 (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} \\
& - \psi_{22}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (\cos(\psi_{11} + \psi_{12}) (a_{13} \cos(\psi_{11} + \psi_{12})) (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}) \\
& + a_{12} \frac{d\psi_{11}}{dt} \cos(\psi_{11}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} \\
& - \psi_{21} - \psi_{22})) - (\text{sen}(\psi_{11} + \psi_{12}) (a_{12} \frac{d\psi_{11}}{dt} \text{sen}(\psi_{11}) + a_{13} \text{sen}(\psi_{11} + \psi_{12}) (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))) / (a_{23} \\
& \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{12} \text{sen}(\psi_{12}) ((\cos(\psi_{11} + \\
& \psi_{12}) \cos(\psi_{21} + \psi_{22}) (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + (\text{sen}(\psi_{11} + \psi_{12}) \text{sen}(\psi_{21} \\
& + \psi_{22}) (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / \text{sen}(\psi_{11} \\
& + \psi_{12} - \psi_{21} - \psi_{22}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) + \\
& (a_{22} \text{sen}(\psi_{22}) ((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2) ((\cos(\psi_{21} + \psi_{22}) (a_{13} \cos(\psi_{11} + \psi_{12})) (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}) + a_{12} \\
& \frac{d\psi_{11}}{dt} \cos(\psi_{11}))) / (a_{13} \text{sen}(\psi_{11} + \\
& \psi_{12} - \psi_{21} - \psi_{22})) - ((a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{12} \text{sen}(\psi_{11} - \psi_{21} - \psi_{22})) ((\cos(\psi_{11} + \psi_{12}) \\
& \cos(\psi_{21} + \psi_{22}) (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))) / \text{sen}(\psi_{11} + \psi_{12} - \\
& \psi_{21} - \psi_{22}) + (\text{sen}(\psi_{11} + \psi_{12}) \text{sen}(\psi_{21} + \psi_{22}) (\frac{d\psi_{11}}{dt} + \\
& \frac{d\psi_{12}}{dt}))) / \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) / (a_{13} \text{sen}(\psi_{11} \\
& + \psi_{12} - \psi_{21} - \psi_{22})) + (\text{sen}(\psi_{21} + \psi_{22}) (a_{12} \frac{d\psi_{11}}{dt} \text{sen}(\psi_{11}) + a_{13} \text{sen}(\psi_{11} + \\
& \psi_{12}) (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (a_{12} \text{sen}(\psi_{12}) ((a_{23} \cos(\psi_{21} + \psi_{22}))^2 (\frac{d\psi_{21}}{dt} \\
& + \frac{d\psi_{22}}{dt}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{23} \text{sen}(\psi_{21} + \psi_{22})^2 (\frac{d\psi_{21}}{dt} \\
& + \frac{d\psi_{22}}{dt}))) / (a_{13} \text{sen}(\psi_{11} + \\
& \psi_{12} - \psi_{21} - \psi_{22}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - \\
& (20 a_{22} a_{23g} \frac{d\psi_{22}}{dt} m_{23} \text{sen}(\psi_{12}) \text{sen}(\psi_{22})) / (23 \text{sen}(\psi_{11} \\
& + \psi_{12} - \psi_{21} - \psi_{22})) - \\
& (a_{12} a_{13g} a_{22} \frac{d\psi_{11}}{dt} m_{13} \text{sen}(\psi_{12}) \text{sen}(\psi_{22})) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))
\end{aligned}''',
    'B.8': r'''\begin{aligned}
c_{22}(\tilde{\mathbf{q}}) = & (a_{23g}^2 m_{23} - (((m_{23} a_{23}^2)/12 + m_{23} a_{23g}^2)(a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) \quad (\text{B.8}) \\
& + a_{22} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + a_{22} a_{23g} m_{23} \cos(\psi_{22}) ((\cos(\psi_{11} \\
& + \psi_{12})(a_{23} \cos(\psi_{21} + \psi_{22}) (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}) + a_{22} \frac{d\psi_{21}}{dt} \cos(\psi_{21}))) / (a_{23} \\
& \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (((\cos(\psi_{11} + \psi_{12}) \cos(\psi_{21} + \\
& \psi_{22}) (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + (\text{sen}(\psi_{11} + \psi_{12}) \text{sen}(\psi_{21} + \\
& \psi_{22}) (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} \\
& - \psi_{21}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (\text{sen}(\psi_{11} + \psi_{12}) (a_{22} \frac{d\psi_{21}}{dt} \text{sen}(\psi_{21}) \\
& + a_{23} \text{sen}(\psi_{21} + \psi_{22}) (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + \\
& (a_{22} \text{sen}(\psi_{22}) ((a_{13} \cos(\psi_{11} + \psi_{12}))^2 (\frac{d\psi_{11}}{dt} \\
& + \frac{d\psi_{12}}{dt}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + (a_{13} \text{sen}(\psi_{11} + \psi_{12})^2 (\frac{d\psi_{11}}{dt} \\
& + \frac{d\psi_{12}}{dt}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \\
& \psi_{22})) - 2a_{22} a_{23g} \frac{d\psi_{22}}{dt} m_{23} \text{sen}(\psi_{22}) - (a_{22} \text{sen}(\psi_{22}) \\
& ((m_{13} a_{13}^2)/12 + m_{13} a_{13g}^2) \\
& ((\cos(\psi_{21} + \psi_{22}) (a_{23} \cos(\psi_{21} + \psi_{22}) (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}) + a_{22} \frac{d\psi_{21}}{dt} \cos(\psi_{21}))) / \\
& (a_{13} \text{sen}(\psi_{11} \\
& + \psi_{12} - \psi_{21} - \psi_{22})) + (\text{sen}(\psi_{21} + \psi_{22}) (a_{22} \frac{d\psi_{21}}{dt} \text{sen}(\psi_{21}) + a_{23} \text{sen}(\psi_{21} + \psi_{22}) \\
& (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) - (((a_{23} \cos(\psi_{21} + \psi_{22}))^2 (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / \\
& (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \\
& \psi_{21} - \psi_{22})) + (a_{23} \text{sen}(\psi_{21} + \psi_{22})^2 (\frac{d\psi_{21}}{dt} + \frac{d\psi_{22}}{dt}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) (a_{23} \text{sen}(\psi_{11} + \psi_{12} \\
& - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) \\
& + (a_{22} \text{sen}(\psi_{22}) ((\cos(\psi_{11} + \psi_{12}) \cos(\psi_{21} + \psi_{22}) (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))) / \text{sen}(\psi_{11} + \psi_{12} - \\
& \psi_{21} - \psi_{22}) + (\text{sen}(\psi_{11} + \psi_{12}) \text{sen}(\psi_{21} + \psi_{22}) (\frac{d\psi_{11}}{dt} + \frac{d\psi_{12}}{dt}))) / \text{sen}(\psi_{11} + \\
& \psi_{12} - \psi_{21} - \psi_{22}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))) / (a_{13} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22})) + \\
& (a_{22} a_{23g} \frac{d\psi_{22}}{dt} m_{23} \text{sen}(\psi_{22}) (200 a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}) + 200 a_{22} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21}))) / \\
& (23 \text{sen}(\psi_{11} \\
& + \psi_{12} - \psi_{21} - \psi_{22})) - (a_{22} a_{23g} \frac{d\psi_{21}}{dt} m_{23} \text{sen}(\psi_{22}) (a_{23} \text{sen}(\psi_{11} + \\
& \psi_{12} - \psi_{21} - \psi_{22}) + a_{22} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21}))) / (a_{23} \text{sen}(\psi_{11} + \psi_{12} - \psi_{21} - \psi_{22}))
\end{aligned}''',
}
