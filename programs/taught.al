{ AL declarations written by the pointing system (Grossman & Taylor, AIM-274)
  for the structure at WORLD; lengths in inches, angles in degrees }
{ no parts }
