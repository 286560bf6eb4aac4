{ The memo's rearrangement of the example (AIM-274): the shape statements
  (GEOMED, SHAFT, ...) left out, the rest grouped by function.  OCR fixed as
  in memo_example.al. }

FRAME beam, bracket, bolt;
FRAME bracket_bore, beam_bore;
FRAME bolt_grasp, bracket_handle;

ASSERT FORM (TYPE, beam, object);
ASSERT FORM (TYPE, bracket, object);

ASSERT FORM (SUBPART, beam, beam_bore);
ASSERT FORM (SUBPART, bracket, bracket_bore);
ASSERT FORM (SUBPART, bracket, bracket_handle);

AFFIX beam_bore TO beam RIGIDLY
    AT TRANS(ROT(Y ,90),VECTOR(0,1.5,6));
AFFIX bracket_bore TO bracket RIGIDLY
    AT TRANS(ROT(X, 180),VECTOR(5.1,2,0));
AFFIX bracket_handle TO bracket RIGIDLY
    AT TRANS(ROT(X,180),NILVEC);

bracket ← FRAME(NILROT,VECTOR(20,40,0));
beam ← FRAME(NILROT,VECTOR( 10,60,0));
bolt ← FRAME(ROT(Y, 180),VECTOR(30,50,5));
