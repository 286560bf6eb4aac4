{ What the figure in the AL manual actually shows, by the memo (AIM-274): its
  three frames and three transes, in the order of the rearranged listing
  (bracket, beam, bolt; beam_bore, bracket_bore, bracket_handle), made into a
  complete file.  The scan garbles four-number vectors; they are read with one
  decimal point each: VECTOR(30,24,2,0) -> VECTOR(30,24.2,0),
  VECTOR(5,1,0,15) -> VECTOR(5.1,0,15), VECTOR(5,1,5,0) -> VECTOR(5.1,5,0). }

FRAME beam, bracket, bolt;
FRAME bracket_bore, beam_bore;
FRAME bracket_handle;

ASSERT FORM (TYPE, beam, OBJECT);
ASSERT FORM (TYPE, bracket, OBJECT);
ASSERT FORM (TYPE, bolt, OBJECT);

ASSERT FORM (SUBPART, beam, beam_bore);
ASSERT FORM (SUBPART, bracket, bracket_bore);
ASSERT FORM (SUBPART, bracket, bracket_handle);

AFFIX beam_bore TO beam RIGIDLY
    AT TRANS(ROT(X,-90*DEG),VECTOR(5.1,0,15));
AFFIX bracket_bore TO bracket RIGIDLY
    AT TRANS(ROT(X,180*DEG),VECTOR(5.1,5,0));
AFFIX bracket_handle TO bracket RIGIDLY
    AT TRANS(ROT(X,180*DEG),VECTOR(0,5,5));

bracket ← FRAME(ROT(Z,60*DEG),VECTOR(40,30,0));
beam ← FRAME(ROT(Z,90*DEG),VECTOR(30,24.2,0));
bolt ← FRAME(ROT(Z,90*DEG)*ROT(X,180*DEG),VECTOR(30,60,5));
