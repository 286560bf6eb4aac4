{ A section of the "very high level" AL example (AL manual, AIM-243), as the
  pointing memo (Grossman & Taylor, AIM-274) reproduces it.  The scan's OCR is
  fixed: bracket-bore -> bracket_bore (and the other hyphenated names),
  VECTOR(0,1,5,6) -> VECTOR(0,1.5,6), CEOMED -> GEOMED, tip-type] -> tip_type1;
  the stray "--" after the SHAFT assertion is dropped. }

FRAME beam, bracket, bolt;
FRAME bracket_bore, beam_bore;
FRAME bolt_grasp, bracket_handle;

ASSERT FORM (TYPE, beam, object);
ASSERT FORM (GEOMED, beam, "beam.B3D");
ASSERT FORM (SUBPART, beam, beam_bore);
AFFIX beam_bore TO beam RIGIDLY
    AT TRANS(ROT(Y,90),VECTOR(0,1.5,6));

ASSERT FORM (TYPE, bracket, object);
ASSERT FORM (GEOMED, bracket, "BRACK.B3D");
ASSERT FORM (SUBPART, bracket, bracket_bore);
ASSERT FORM (SUBPART, bracket, bracket_handle);
AFFIX bracket_bore TO bracket RIGIDLY
    AT TRANS(ROT(X, 180),VECTOR(5.1,2,0));
AFFIX bracket_handle TO bracket RIGIDLY
    AT TRANS(ROT(X, 180),NILVEC);

ASSERT FORM (TYPE, bolt, SHAFT);
ASSERT FORM (DIAMETER, bolt, 0.5*CM);
ASSERT FORM (TOP_END, bolt, head_type1);
ASSERT FORM (BOTTOM_END, bolt, tip_type1);
ASSERT FORM (TYPE, tip_type1, FLAT_END);

{ ... }
bracket ← FRAME(NILROT,VECTOR(20,40,0));
beam ← FRAME(NILROT,VECTOR( 10,60,0));
bolt ← FRAME(ROT(Y,180),VECTOR(30,50,5));
