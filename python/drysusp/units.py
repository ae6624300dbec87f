"""Unit factors: multiply to get SI (``width = 2 * mm``), divide to read (``p / kPa``)."""

nm = 1e-9  #: metre per nanometre
um = 1e-6  #: metre per micrometre
mm = 1e-3  #: metre per millimetre
kPa = 1e3  #: pascal per kilopascal
